/// @file checkpoint_head.hpp
/// @brief The part of a training checkpoint a policy is read from: the state file's name, magic and
/// version, the AGNT record's tag and version, and the head of that record (the input layout, then the
/// actor with its Adam state), which `sac::agent` writes with the function a policy reader reads it with.
///
/// These live below `sac/` so that a program that only acts (a robot's, `deploy/`) reads the policy of
/// a checkpoint without compiling the trainer (docs/deploy.md).
#pragma once

#include <cstdint>
#include <filesystem>

#include "lans/core/archive.hpp"
#include "lans/core/record_io.hpp"
#include "lans/data/input_layout.hpp"
#include "lans/nn/adam.hpp"
#include "lans/nn/serialize.hpp"

namespace lans {

/// @brief Magic of a checkpoint's state file (state.bin).
inline constexpr file_magic checkpoint_state_magic = {'L', 'A', 'N', 'S', 'C', 'K', 'P', 'T'};
/// @brief Version of the state file (4: every record an archive of one serialize; 3: records written
/// field by field, with a LANSNET record per network inside AGNT; 2: one file, checkpoint.bin, holding
/// everything). A file of any other version is refused naming its version.
inline constexpr std::uint32_t checkpoint_state_version = 4;
/// @brief Tag of the agent's record in the state file (after TRNR, the trainer's).
inline constexpr record_tag agent_record_tag = make_tag("AGNT");
/// @brief Version of the AGNT record (4: the archive's fields, no inner framing; 3: the input layout
/// first, then a LANSNET record per network). A record of another version is refused naming its version.
inline constexpr std::uint32_t agent_record_version = 4;

/// @brief The state file inside a checkpoint directory.
[[nodiscard]] inline std::filesystem::path checkpoint_state_path(const std::filesystem::path& dir) {
  return dir / "state.bin";
}

namespace detail {

// The head of the AGNT record: the policy's input layout, then its actor with the actor's Adam state.
// `after_layout` runs between the two on a read (the agent checks the layout against its own; a policy
// reader sizes its actor from it). The agent's record continues with the critics; a policy reader stops
// here (the record's checksum, verified before any field is read, covers the rest).
template <Archive Ar, class Actor, class AfterLayout>
void agent_record_head(Ar& ar, input_layout& layout, Actor& actor, nn::adam<typename Actor::scalar>& opt,
                       AfterLayout&& after_layout) {
  ar(field("layout", layout));
  if constexpr (Ar::is_reading) after_layout();
  ar(field("actor", nn::with_adam(actor, opt)));
}

}  // namespace detail

}  // namespace lans
