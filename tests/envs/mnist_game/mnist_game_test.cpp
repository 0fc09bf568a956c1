// MnistGame-v0 behaviour: op lists and config errors, the SPEC's derived facts (shortest
// distances, random-policy episode lengths), what each step shows, and the observation modes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <set>

#include "core/error.h"
#include "envs/mnist_game/env.h"
#include "envs/mnist_game/mnist_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

std::string op_list(const std::vector<MnistOp>& ops) {
  std::string s;
  for (const auto& op : ops) {
    if (!s.empty()) s += ',';
    s += op.text();
  }
  return s;
}

TEST(MnistGameOps, PresetsAndListsParse) {
  EXPECT_EQ(op_list(parse_mnist_ops("linear")), "-1,+1");
  EXPECT_EQ(op_list(parse_mnist_ops("linear4")), "-1,+1,-1,+1");
  EXPECT_EQ(op_list(parse_mnist_ops("complex")), "+0,+1,*2,*3");
  EXPECT_EQ(op_list(parse_mnist_ops(" +3, -2 ,*7")), "+3,-2,*7");
  const auto ops = parse_mnist_ops("+3,-2,*7");
  EXPECT_EQ(ops[0].apply(8), 1);
  EXPECT_EQ(ops[1].apply(1), 9);
  EXPECT_EQ(ops[2].apply(6), 2);
}

TEST(MnistGameOps, MalformedListsAreConfigErrorsQuotingTheText) {
  const std::pair<const char*, const char*> cases[] = {
      {"+1,/2", "\"/2\" is not +k, -k or *k"},
      {"+10", "operand 10 of op \"+10\" is out of range [0, 9]"},
      {"", "empty op"},
      {"+1,", "empty op"},
      {"*", "\"*\" needs an integer operand 0-9"},
      {"+x", "\"+x\" needs an integer operand 0-9"},
      {"simple", "\"simple\" is not +k"},
  };
  for (const auto& [text, expected] : cases) {
    const auto msg = error_message<ConfigError>([&t = text] { parse_mnist_ops(t); });
    EXPECT_NE(msg.find(expected), std::string::npos) << text << " -> " << msg;
    EXPECT_NE(msg.find(std::string("'ops' = \"") + text + "\""), std::string::npos) << msg;
  }
}

TEST(MnistGameConfig, BadValuesAreConfigErrors) {
  const std::string dir = write_fixture_dir();
  const std::pair<nlohmann::json, const char*> cases[] = {
      {{{"targets", nlohmann::json::array()}}, "'targets' = [] is empty"},
      {{{"targets", {10}}}, "10 is not a digit 0-9"},
      {{{"targets", {1, 1}}}, "digit 1 is listed twice"},
      {{{"obs", "rgb"}}, "'obs' = \"rgb\", expected \"pixels\", \"index\" or \"digit\""},
      {{{"split", "test"}}, "'split' = \"test\""},
      {{{"ops", {"+1", 2}}}, "op 2 is not a string"},
      {{{"ops", nlohmann::json::array()}}, "'ops' = [] is an empty op list"},
      {{{"ops", "+1,%3"}}, "\"%3\" is not +k"},
      {{{"colour", 1}}, "unknown config key 'colour'"},
      {{{"max_episode_steps", 0}}, "'max_episode_steps' = 0 is out of range"},
  };
  for (const auto& [config, expected] : cases) {
    nlohmann::json c = config;
    c["data_dir"] = dir;
    const auto msg = error_message<ConfigError>([&] { make_mnist(4, c); });
    EXPECT_NE(msg.find(expected), std::string::npos) << config.dump() << " -> " << msg;
  }
  // A JSON array of ops is the same as the comma list.
  auto env = make_mnist(2, {{"data_dir", dir}, {"ops", {"+1", "*3"}}});
  EXPECT_EQ(env->spec().num_actions, 2);
  EXPECT_EQ(env->spec().config["ops"], "+1,*3");
}

TEST(MnistGameData, MissingDataSaysHowToFetchIt) {
  const auto empty = std::filesystem::path(write_temp_file("x", "")).parent_path().string();
  const auto msg = error_message<FileError>([&] { make_mnist(1, {{"data_dir", empty}}); });
  EXPECT_NE(msg.find("not found in " + empty), std::string::npos) << msg;
  EXPECT_NE(msg.find("scripts/fetch_mnist.sh"), std::string::npos) << msg;
  EXPECT_NE(msg.find("SHOAL_MNIST_DIR"), std::string::npos) << msg;
}

TEST(MnistGameData, EveryDigitNeedsAnImage) {
  MnistSet set = make_fixture_set();
  for (auto& l : set.labels)
    if (l == 7) l = 8;
  const auto msg = error_message<FileError>([&] { make_mnist_pool(set); });
  EXPECT_NE(msg.find("no image of digit 7"), std::string::npos) << msg;
}

TEST(MnistGameData, PoolIsSharedBetweenEnvs) {
  const std::string dir = write_fixture_dir();
  const auto a = load_mnist_pool(dir, "train");
  const auto b = load_mnist_pool(dir, "train");
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(a->count, 60);
  for (int d = 0; d < 10; ++d)
    for (int32_t k = a->digit_begin[d]; k < a->digit_begin[d + 1]; ++k)
      EXPECT_EQ(a->labels[a->ids_by_digit[k]], d);
}

// Breadth-first search over the op graph from every start to the target.
std::vector<int32_t> distances_to(const MnistGameModel& m, int32_t target) {
  std::vector<int32_t> out;
  for (int32_t start = 1; start <= 9; ++start) {
    std::vector<int32_t> dist(10, -1);
    std::deque<int32_t> queue{start};
    dist[start] = 0;
    while (!queue.empty()) {
      const int32_t d = queue.front();
      queue.pop_front();
      for (int32_t a = 0; a < m.num_actions; ++a) {
        const int32_t n = m.next[d * m.num_actions + a];
        if (dist[n] < 0) {
          dist[n] = dist[d] + 1;
          queue.push_back(n);
        }
      }
    }
    out.push_back(dist[target]);
  }
  return out;
}

MnistGameModel model_of(const std::string& ops) {
  const std::string dir = write_fixture_dir();
  const EnvSpec spec = mnist_game_spec({{"ops", ops}, {"data_dir", dir}});
  return build_mnist_game_model(spec, load_mnist_pool(dir, "train"));
}

TEST(MnistGameFacts, ShortestDistancesToZeroAreTheSpecs) {
  EXPECT_EQ(distances_to(model_of("linear"), 0), (std::vector<int32_t>{1, 2, 3, 4, 5, 4, 3, 2, 1}));
  EXPECT_EQ(distances_to(model_of("linear4"), 0),
            (std::vector<int32_t>{1, 2, 3, 4, 5, 4, 3, 2, 1}));
  EXPECT_EQ(distances_to(model_of("complex"), 0),
            (std::vector<int32_t>{3, 3, 2, 2, 1, 3, 3, 2, 1}));
}

// Mean and variance of the episode length under a uniform random policy, start uniform over
// 1..9, target 0, solved exactly: m = 1 + P m and s = 1 + P (2 m + s) over the transient digits
// (m first, s second moment), by Gaussian elimination.
struct LengthMoments {
  std::vector<double> mean_by_start;
  double mean = 0, variance = 0;
};

std::vector<double> solve_transient(const MnistGameModel& m, const std::vector<double>& rhs) {
  // (I - P) x = rhs on digits 1..9.
  double a[9][10] = {};
  for (int r = 0; r < 9; ++r) {
    a[r][r] = 1.0;
    for (int32_t k = 0; k < m.num_actions; ++k) {
      const int32_t n = m.next[(r + 1) * m.num_actions + k];
      if (n != 0) a[r][n - 1] -= 1.0 / m.num_actions;
    }
    a[r][9] = rhs[r];
  }
  for (int c = 0; c < 9; ++c) {
    int p = c;
    for (int r = c + 1; r < 9; ++r)
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    std::swap(a[c], a[p]);
    for (int r = 0; r < 9; ++r) {
      if (r == c) continue;
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < 10; ++k) a[r][k] -= f * a[c][k];
    }
  }
  std::vector<double> x(9);
  for (int r = 0; r < 9; ++r) x[r] = a[r][9] / a[r][r];
  return x;
}

LengthMoments random_policy_lengths(const MnistGameModel& m) {
  LengthMoments out;
  out.mean_by_start = solve_transient(m, std::vector<double>(9, 1.0));
  // rhs of the second moment: 1 + 2 (P m) = 1 + 2 (m - 1) = 2 m - 1.
  std::vector<double> rhs(9);
  for (int r = 0; r < 9; ++r) rhs[r] = 2 * out.mean_by_start[r] - 1;
  const auto second = solve_transient(m, rhs);
  double s = 0;
  for (int r = 0; r < 9; ++r) {
    out.mean += out.mean_by_start[r] / 9;
    s += second[r] / 9;
  }
  out.variance = s - out.mean * out.mean;
  return out;
}

TEST(MnistGameFacts, ExactRandomPolicyLengthsAreTheSpecs) {
  const auto linear = random_policy_lengths(model_of("linear"));
  for (int k = 1; k <= 9; ++k) EXPECT_NEAR(linear.mean_by_start[k - 1], k * (10 - k), 1e-9);
  EXPECT_NEAR(linear.mean, 18.33, 0.005);
  EXPECT_NEAR(random_policy_lengths(model_of("complex")).mean, 22.72, 0.005);
}

// The env under a uniform random policy: the first episode of each of n envs, with a time limit
// far beyond any episode seen, so truncation does not bias the mean. The tolerance is 5
// standard errors of the mean, sqrt(variance / n) from the exact variance: linear sd 19.65 ->
// 5 se = 0.69 at n = 20000; complex sd 22.45 -> 0.79. (The runs are seeded, so the test is
// deterministic; the tolerance is how far a correct env may sit from the exact value.)
TEST(MnistGameFacts, RandomPolicyEpisodeLengthsMatchTheSpec) {
  const std::string dir = write_fixture_dir();
  constexpr int64_t kN = 20000;
  for (const std::string ops : {"linear", "complex"}) {
    const auto exact = random_policy_lengths(model_of(ops));
    auto env = make_mnist(
        kN, {{"data_dir", dir}, {"ops", ops}, {"obs", "digit"}, {"max_episode_steps", 1 << 20}},
        AutoresetMode::NextStep, {2, 0});
    env->reset(uint64_t{2024});
    const int32_t a = env->spec().num_actions;
    std::vector<int32_t> actions(kN), first_length(kN, 0);
    int64_t open = kN;
    for (uint32_t t = 1; open > 0 && t < 100000; ++t) {
      for (int64_t i = 0; i < kN; ++i) actions[i] = random_action(i, t, a);
      env->step(actions);
      for (int64_t i = 0; i < kN; ++i) {
        if (first_length[i] == 0 && env->terminated()[i]) {
          first_length[i] = env->episode_length()[i];
          --open;
        }
        ASSERT_FALSE(env->truncated()[i]);
      }
    }
    ASSERT_EQ(open, 0);
    double mean = 0;
    for (int32_t l : first_length) mean += static_cast<double>(l) / kN;
    const double tolerance = 5 * std::sqrt(exact.variance / kN);
    std::printf("%s: mean first-episode length %.3f, exact %.3f, sd %.2f, tolerance %.3f\n",
                ops.c_str(), mean, exact.mean, std::sqrt(exact.variance), tolerance);
    EXPECT_NEAR(mean, exact.mean, tolerance) << ops;
  }
}

// Pixels mode: every shown image (and goal image) is one of the pool's images of the hidden
// digit (the fixture writes label and id into the first pixels), the observation row is that
// image exactly, and over a run every image of a digit gets shown.
TEST(MnistGameSteps, ShownImagesHaveTheHiddenDigitAndVary) {
  const MnistSet set = make_fixture_set();
  const std::string dir = write_fixture_dir(set);
  constexpr int64_t kN = 64;
  auto env = make_mnist(kN, {{"data_dir", dir}, {"ops", "complex"}, {"targets", {0, 5}}});
  env->reset(uint64_t{3});
  std::vector<std::set<int32_t>> seen(10);
  std::vector<int32_t> actions(kN);
  std::vector<int32_t> previous(kN, -1);
  int64_t repeats = 0, steps = 0;
  auto check = [&] {
    const auto* obs = reinterpret_cast<const uint8_t*>(env->observation_bytes().data());
    const auto* goal = reinterpret_cast<const uint8_t*>(env->output_bytes("goal").data());
    for (int64_t i = 0; i < kN; ++i) {
      const int32_t digit = env->info("digit")[i], image = env->info("image")[i];
      const uint8_t* row = obs + i * kMnistImageBytes;
      ASSERT_EQ(row[0], digit) << "env " << i;
      ASSERT_EQ(row[1] + 256 * row[2], image);
      ASSERT_EQ(
          std::memcmp(row, set.images.pixels.data() + image * kMnistImageBytes, kMnistImageBytes),
          0);
      const uint8_t* g = goal + i * kMnistImageBytes;
      ASSERT_EQ(g[0], env->info("goal_digit")[i]);
      ASSERT_EQ(g[1] + 256 * g[2], env->info("goal_image")[i]);
      ASSERT_TRUE(env->info("goal_digit")[i] == 0 || env->info("goal_digit")[i] == 5);
      seen[digit].insert(image);
      repeats += image == previous[i];
      previous[i] = image;
      ++steps;
    }
  };
  check();
  for (int t = 1; t <= 300; ++t) {
    for (int64_t i = 0; i < kN; ++i) actions[i] = random_action(i, t, 4);
    env->step(actions);
    check();
  }
  for (int d = 0; d < 10; ++d) EXPECT_EQ(seen[d].size(), 6u) << "digit " << d;
  // An image repeats from one step to the next at most when the digit stays and the draw
  // repeats (1/6 of the +0 steps here): far below a tenth of all steps.
  EXPECT_LT(repeats, steps / 10);
}

// Starts are uniform over the digits other than the goal; reward 1 and terminated exactly on
// reaching the goal.
TEST(MnistGameSteps, StartsAvoidTheGoalAndTheGoalEndsTheEpisode) {
  const std::string dir = write_fixture_dir();
  constexpr int64_t kN = 9000;
  auto env = make_mnist(kN, {{"data_dir", dir}, {"obs", "digit"}, {"targets", {3}}},
                        AutoresetMode::NextStep, {2, 0});
  env->reset(uint64_t{77});
  std::vector<int64_t> count(10, 0);
  for (int64_t i = 0; i < kN; ++i) ++count[env->observation<int32_t>()[i]];
  EXPECT_EQ(count[3], 0);
  // Each of 9 digits has probability 1/9: 1000 expected, sd ~ 31.
  for (int d = 0; d < 10; ++d)
    if (d != 3) {
      EXPECT_NEAR(count[d], 1000, 160) << "digit " << d;
    }
  std::vector<int32_t> actions(kN);
  for (int t = 1; t <= 30; ++t) {
    for (int64_t i = 0; i < kN; ++i) actions[i] = random_action(i, t, 2);
    const std::vector<uint8_t> ended(env->terminated().begin(), env->terminated().end());
    env->step(actions);
    for (int64_t i = 0; i < kN; ++i) {
      if (ended[i]) continue;  // NextStep: this step was a reset
      const bool at_goal = env->observation<int32_t>()[i] == 3;
      ASSERT_EQ(env->terminated()[i] != 0, at_goal);
      ASSERT_EQ(env->reward()[i], at_goal ? 1.0f : 0.0f);
    }
  }
}

// The three observation modes run the same game: the same seed gives the same digits and
// image ids, and each mode shows its own view of them.
TEST(MnistGameModes, ModesShareTrajectoriesAndShowTheirView) {
  const MnistSet set = make_fixture_set();
  const std::string dir = write_fixture_dir(set);
  constexpr int64_t kN = 50;
  std::vector<std::unique_ptr<BatchEnv>> envs;
  for (const char* obs : {"pixels", "index", "digit"})
    envs.push_back(make_mnist(kN, {{"data_dir", dir}, {"obs", obs}, {"ops", "linear4"}}));
  EXPECT_EQ(envs[0]->spec().observation.dtype, DType::UInt8);
  EXPECT_EQ(envs[0]->spec().observation.shape, (std::vector<int64_t>{28, 28}));
  EXPECT_EQ(envs[1]->spec().observation.high, 59);
  EXPECT_EQ(envs[2]->spec().observation.high, 9);
  EXPECT_EQ(envs[0]->spec().outputs.at(0).row_bytes(), 784u);
  EXPECT_EQ(envs[1]->spec().num_actions, 4);
  for (auto& e : envs) e->reset(uint64_t{9});
  std::vector<int32_t> actions(kN);
  for (int t = 0; t <= 60; ++t) {
    if (t > 0) {
      for (int64_t i = 0; i < kN; ++i) actions[i] = random_action(i, t, 4);
      for (auto& e : envs) e->step(actions);
    }
    for (int64_t i = 0; i < kN; ++i) {
      const int32_t image = envs[1]->observation<int32_t>()[i];
      ASSERT_EQ(envs[0]->info("image")[i], image);
      ASSERT_EQ(envs[2]->info("image")[i], image);
      ASSERT_EQ(envs[2]->observation<int32_t>()[i], set.labels[image]);
      ASSERT_EQ(envs[1]->output<int32_t>("goal")[i], envs[0]->info("goal_image")[i]);
      ASSERT_EQ(envs[2]->output<int32_t>("goal")[i], envs[0]->info("goal_digit")[i]);
      ASSERT_EQ(std::memcmp(envs[0]->observation_bytes().data() + i * kMnistImageBytes,
                            set.images.pixels.data() + image * kMnistImageBytes, kMnistImageBytes),
                0);
    }
  }
}

// linear4 is the author's gym env: actions 0 and 2 subtract one, 1 and 3 add one.
TEST(MnistGameModes, Linear4MapsTheAuthorsActionIds) {
  const auto m = model_of("linear4");
  for (int32_t d = 0; d < 10; ++d) {
    EXPECT_EQ(m.next[d * 4 + 0], (d + 9) % 10);
    EXPECT_EQ(m.next[d * 4 + 2], (d + 9) % 10);
    EXPECT_EQ(m.next[d * 4 + 1], (d + 1) % 10);
    EXPECT_EQ(m.next[d * 4 + 3], (d + 1) % 10);
  }
}

TEST(MnistGameModes, BadActionIsRejectedAndNothingSteps) {
  const std::string dir = write_fixture_dir();
  auto env = make_mnist(3, {{"data_dir", dir}, {"obs", "index"}});
  env->reset(uint64_t{1});
  const std::vector<int32_t> before(env->observation<int32_t>().begin(),
                                    env->observation<int32_t>().end());
  const auto msg = error_message<InvalidArgument>([&] {
    env->step(std::vector<int32_t>{0, 2, 1});
  });
  EXPECT_NE(msg.find("action 2 of env 1 is out of range [0, 1]"), std::string::npos) << msg;
  EXPECT_TRUE(std::equal(before.begin(), before.end(), env->observation<int32_t>().begin()));
  EXPECT_EQ(env->episode_length()[0], 0);
}

}  // namespace
}  // namespace shoal
