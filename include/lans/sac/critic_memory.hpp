/// @file critic_memory.hpp
/// @brief Which actions the recurrent critics' hidden states roll through when SAC evaluates sampled actions.
#pragma once

#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lans::sac {

/// @brief The history summarised by the critics' GRU state h_t in the target and actor-loss terms.
///
/// The paper defines phi_i(o_t, a_t, h_t) = (Q_i(o_t, a_t, h_t), h_{t+1}) (Sec. 3.2), h_t summarising
/// the history actually lived; `replayed` follows it (docs/paper-readings.md §17). `sampled` is what a
/// framework that simply reruns a recurrent critic on the sampled action sequence does.
enum class critic_memory_mode {
  /// @brief States from the replayed actions; a sampled action enters only Q at its own step.
  replayed,
  /// @brief The critics' memory rolls through sampled actions (the whole window rerun on them).
  sampled,
};

/// @brief The configuration name of a mode: "replayed" or "sampled".
[[nodiscard]] constexpr std::string_view to_string(critic_memory_mode m) noexcept {
  return m == critic_memory_mode::sampled ? "sampled" : "replayed";
}

/// @brief Parses "replayed" or "sampled" (surrounding blanks ignored); throws `std::invalid_argument`
/// naming the unknown value and listing the known ones.
[[nodiscard]] inline critic_memory_mode parse_critic_memory(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  for (const auto m : {critic_memory_mode::replayed, critic_memory_mode::sampled}) {
    if (text == to_string(m)) return m;
  }
  throw std::invalid_argument("lans::sac::parse_critic_memory: critic_memory = \"" + std::string(text) +
                              "\" is unknown; known: replayed, sampled");
}

/// @brief The modes as config files spell them, for `config_table::schema`.
[[nodiscard]] constexpr std::string_view config_choices(critic_memory_mode) noexcept {
  return "replayed, sampled";
}

/// @brief Parses a mode for configuration tables (`lans::config_table`).
inline void parse_config_value(std::string_view text, critic_memory_mode& out) {
  out = parse_critic_memory(text);
}

/// @brief Writes the configuration name of the mode.
inline std::ostream& operator<<(std::ostream& os, critic_memory_mode m) { return os << to_string(m); }

}  // namespace lans::sac
