// Tests of the checkpoint head: the AGNT record sac::agent writes begins with what a policy reader
// reads, so that a checkpoint's policy loads without the trainer and equals the trained actor.
#include "lans/policy/checkpoint_head.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "../sac/checkpoint_fixture.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/core/archive.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/presets.hpp"
#include "lans/sac/trainer.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using spec_t = lans::sac::small_spec;
using agent_t = lans::sac::agent<spec_t>;

static_assert(agent_t::record_version == lans::agent_record_version);
static_assert(lans::sac::checkpoint_version == lans::checkpoint_state_version);
static_assert(lans::sac::detail::checkpoint_magic == lans::checkpoint_state_magic);

// The head alone, read from an agent's record: the layout, the actor and the actor's Adam state.
struct head_only {
  lans::input_layout layout;
  agent_t::actor_type actor{1, 1};
  lans::nn::adam<float> opt{actor};
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    lans::detail::agent_record_head(ar, layout, actor, opt, [&] {
      actor = agent_t::actor_type(layout.dim(), layout.action_dim);
      opt = lans::nn::adam<float>(actor);
    });
  }
};
}  // namespace

TEST_CASE("checkpoint head: an agent's AGNT record starts with its layout and its actor") {
  const auto l = lans::encoding_for<amdp_t>(0.5).layout();
  const agent_t a(l, 7, lans::sac::train_config::from_spec<spec_t>());
  std::stringstream ss;
  a.save(ss);
  const std::string payload =
      lans::read_record(ss, lans::agent_record_tag, lans::agent_record_version, "test");
  head_only h;
  lans::input_archive ar(payload, "AGNT");
  ar(h);
  CHECK(h.layout == l);
  CHECK(h.actor.params() == a.actor().params());
  CHECK(ar.remaining() > 0);  // the critics follow
  // Written alone, the head is the record's first bytes.
  CHECK(payload.substr(0, lans::archived_size(h)) == lans::to_archive_bytes(h));
}

TEST_CASE("checkpoint head: a trainer's checkpoint loads as a policy equal to its actor") {
  namespace cf = checkpoint_fixture;
  cf::tr_t tr(cf::target(), cf::target(), lans::no_noise{}, cf::tiny(), 5);
  tr.run_rollout();
  tr.run_rollout();
  const auto dir = cf::scratch("lans_test_checkpoint_head", "ck");
  lans::sac::save_checkpoint(dir, tr);
  const auto p = lans::load_policy<cf::tr_t::agent_type::actor_type>(dir);
  CHECK(p.actor().params() == tr.learner().actor().params());
  CHECK(p.layout() == tr.learner().layout());
}
