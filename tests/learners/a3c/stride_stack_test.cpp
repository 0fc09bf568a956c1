// The evaluation's strided frame stack (learners/a3c/stride_stack.h): its premise, that the env
// draws every frame of its stack as the newest frame of that step was drawn, so that stride 1 is
// the env's own stack; stride 3 against the frames it should pick; a non-stack observation is a
// ConfigError naming the key.
#include "learners/a3c/stride_stack.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/error.h"
#include "envs/monster_kong/kong_env_util.h"
#include "learners/a3c/evaluate.h"

namespace shoal::a3c {
namespace {

using Frame = std::vector<std::uint8_t>;

// Random play on 12 envs of a pixel config at action repeat 1 for 120 steps, with autoresets;
// at every step each env's observation, its stride-1 and stride-3 stacks are checked against
// the newest frames of its episode so far (steps before the first count as the first).
void check_stacks(const nlohmann::json& config) {
  const std::int64_t n = 12;
  auto env = testing::make_kong(n, config, {2, 0}, AutoresetMode::SameStep);
  const auto& shape = env->spec().observation.shape;
  ASSERT_EQ(shape.size(), 3u);
  const std::int64_t frames = shape[0], bytes = shape[1] * shape[2], row = frames * bytes;
  StrideStack one(n, frames, bytes, 1), three(n, frames, bytes, 3);
  std::vector<std::vector<Frame>> episode(n);  // each env's newest frames this episode
  std::vector<std::int32_t> actions(n);
  Frame got(static_cast<std::size_t>(row));
  const auto expect = [&](std::int64_t b, const std::uint8_t* stack, std::int64_t stride, int t) {
    const auto& e = episode[b];
    for (std::int64_t j = 0; j < frames; ++j) {
      const std::int64_t back = (frames - 1 - j) * stride;
      const std::int64_t k =
          std::max<std::int64_t>(0, static_cast<std::int64_t>(e.size()) - 1 - back);
      ASSERT_EQ(std::memcmp(stack + j * bytes, e[k].data(), bytes), 0)
          << "env " << b << " step " << t << " slot " << j << " stride " << stride;
    }
  };
  env->reset(std::uint64_t{7});
  for (int t = 0; t < 120; ++t) {
    const auto* obs = reinterpret_cast<const std::uint8_t*>(env->observation_bytes().data());
    for (std::int64_t b = 0; b < n; ++b) {
      const std::uint8_t* o = obs + b * row;
      episode[b].emplace_back(o + (frames - 1) * bytes, o + row);
      if (episode[b].size() == 1) {
        one.start(b, o);
        three.start(b, o);
      } else {
        one.push(b, o);
        three.push(b, o);
      }
      expect(b, o, 1, t);  // the env's own stack
      one.write(b, got.data());
      ASSERT_EQ(std::memcmp(got.data(), o, row), 0) << "stride 1, env " << b << " step " << t;
      three.write(b, got.data());
      expect(b, got.data(), 3, t);
    }
    testing::random_kong_actions(actions, 5, t);
    env->step(actions);
    const auto term = env->terminated(), trunc = env->truncated();
    for (std::int64_t b = 0; b < n; ++b)
      if (term[b] || trunc[b]) episode[b].clear();  // the observation is the next episode's
  }
}

TEST(StrideStack, WholeScreenStackIsItsStepsNewestFrames) {
  check_stacks({{"obs", "pixels"}, {"action_repeat", 1}, {"max_episode_steps", 40}});
}

TEST(StrideStack, PlayerCameraStackIsItsStepsNewestFrames) {
  check_stacks({{"obs", "pixels"},
                {"camera", "player"},
                {"obs_size", 42},
                {"action_repeat", 1},
                {"max_episode_steps", 40},
                {"levels", {{"family", "target"}, {"start", 0}, {"count", 0}}}});
}

TEST(StrideStack, NonStackObservationIsAConfigErrorNamingTheKey) {
  A3cConfig cfg = parse_a3c_config(
      {{"preset", "symbolic"}, {"eval_stack_every", 4}, {"env", {{"max_episode_steps", 5}}}});
  const auto model = make_model(cfg);
  std::vector<float> params(static_cast<std::size_t>(model->layout().size()), 0.0f);
  try {
    evaluate_policy(cfg, params, 2, 1);
    ADD_FAILURE() << "a symbolic observation took a strided stack";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'eval_stack_every' = 4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stack of uint8 frames"), std::string::npos) << msg;
  }
  EXPECT_THROW(parse_a3c_config({{"eval_stack_every", 0}}), ConfigError);
  EXPECT_THROW(parse_a3c_config({{"eval_stack_every", 65}}), ConfigError);
}

}  // namespace
}  // namespace shoal::a3c
