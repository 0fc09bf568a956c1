#include "learners/world_model/evaluate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "io/bitmap_font.h"
#include "io/png.h"
#include "learners/world_model/planner.h"
#include "learners/world_model/rollout.h"

namespace shoal::wm {
namespace {

std::vector<const std::uint8_t*> image_rows(const MnistImagePool& pool,
                                            std::span<const std::int32_t> ids) {
  std::vector<const std::uint8_t*> rows(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    rows[i] = pool.pixels.data() + std::int64_t{ids[i]} * kMnistImageBytes;
  return rows;
}

constexpr std::int32_t kDigits = 10;

}  // namespace

std::vector<std::array<std::int64_t, 3>> success_by_distance(const PlannerEval& e) {
  std::vector<std::array<std::int64_t, 3>> rows;
  for (std::size_t d = 1; d <= e.games_at_distance.size(); ++d) {
    const std::size_t i = d % e.games_at_distance.size();  // unreachable (index 0) last
    if (e.games_at_distance[i] > 0)
      rows.push_back(
          {static_cast<std::int64_t>(i), e.games_at_distance[i], e.successes_at_distance[i]});
  }
  return rows;
}

std::int32_t shortest_distance(const GameSource& source, std::int32_t from, std::int32_t to) {
  std::vector<std::int32_t> dist(kDigits, -1);
  std::vector<std::int32_t> frontier{from};
  dist[from] = 0;
  for (std::size_t i = 0; i < frontier.size(); ++i) {
    const std::int32_t d = frontier[i];
    if (d == to) return dist[d];
    for (std::int32_t a = 0; a < source.num_actions(); ++a) {
      const std::int32_t next = source.next_digit(d, a);
      if (dist[next] < 0) {
        dist[next] = dist[d] + 1;
        frontier.push_back(next);
      }
    }
  }
  return 0;
}

PlannerEval evaluate_planner(const WorldModel& model, const float* params, GameSource& source,
                             std::int64_t games, std::uint64_t first_seed, std::int64_t depth,
                             const ParallelConfig& parallel) {
  PlannerEval r;
  r.games = games;
  if (games <= 0) return r;
  auto env = source.make_batch(games, first_seed);
  // Each game's start distance, for the success by distance.
  std::vector<std::int32_t> distance(games);
  {
    const auto digit = env->info("digit"), goal_digit = env->info("goal_digit");
    for (std::int64_t i = 0; i < games; ++i)
      distance[i] = shortest_distance(source, digit[i], goal_digit[i]);
  }
  r.games_at_distance.assign(kDigits, 0);
  r.successes_at_distance.assign(kDigits, 0);
  for (const std::int32_t d : distance) ++r.games_at_distance[d];
  const std::int64_t lat = model.shape().latent;
  std::vector<float> z(lat * games), zg(lat * games);
  {
    const std::vector<std::int32_t> obs(env->observation<std::int32_t>().begin(),
                                        env->observation<std::int32_t>().end());
    const auto goal = env->output<std::int32_t>("goal");
    const std::vector<std::int32_t> goal_ids(goal.begin(), goal.end());
    const auto rows = image_rows(source.pool(), obs);
    const auto goal_rows = image_rows(source.pool(), goal_ids);
    model.encode_parallel(params, rows.data(), games, z.data(), parallel);
    model.encode_parallel(params, goal_rows.data(), games, zg.data(), parallel);
  }
  const BfsPlanner planner(model, params, depth);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanBatch plan = planner.plan(z.data(), zg.data(), games, parallel);
  r.seconds_planning = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Run each plan once in the engine; a game counts from its first step to its plan's end.
  std::vector<std::uint8_t> done(games, 0);
  std::vector<std::int32_t> actions(games, 0);
  for (std::int64_t t = 0; t < depth; ++t) {
    for (std::int64_t i = 0; i < games; ++i) {
      const bool active = !done[i] && t < plan.length[i];
      actions[i] = active ? plan.actions[i * depth + t] : 0;
      if (!active) done[i] = 1;
    }
    env->step(actions);
    const auto term = env->terminated();
    for (std::int64_t i = 0; i < games; ++i)
      if (!done[i] && term[i]) {
        ++r.successes;
        ++r.successes_at_distance[distance[i]];
        done[i] = 1;
      }
  }
  double len = 0;
  for (auto l : plan.length) len += l;
  r.mean_plan_length = len / games;
  return r;
}

NmiEval evaluate_nmi(const WorldModel& model, const float* params, const GameSource& source,
                     std::int64_t sequences, std::int64_t steps, const KMeansConfig& kmeans_config,
                     NmiNorm norm, std::uint64_t seed, const ParallelConfig& parallel) {
  if (sequences < kmeans_config.clusters || steps < 0)
    throw InvalidArgument("evaluate_nmi: " + std::to_string(sequences) + " sequences and " +
                          std::to_string(steps) + " steps; need at least " +
                          std::to_string(kmeans_config.clusters) + " sequences and steps >= 0");
  const MnistImagePool& pool = source.pool();
  const std::int64_t lat = model.shape().latent, na = model.shape().num_actions;
  // Start images uniform over the pool, actions uniform; true digits follow the op table.
  std::vector<std::int32_t> ids(sequences), actions(sequences * steps);
  std::vector<std::int32_t> digits(sequences * (steps + 1));
  for (std::int64_t s = 0; s < sequences; ++s) {
    CounterRng rng(seed, static_cast<std::uint32_t>(s), 0, RngStream::Policy);
    ids[s] = static_cast<std::int32_t>(rng.uniform_int(static_cast<std::uint32_t>(pool.count)));
    std::int32_t d = pool.labels[ids[s]];
    digits[s] = d;
    for (std::int64_t j = 0; j < steps; ++j) {
      const auto a = static_cast<std::int32_t>(rng.uniform_int(static_cast<std::uint32_t>(na)));
      actions[s * steps + j] = a;
      d = source.next_digit(d, a);
      digits[(j + 1) * sequences + s] = d;
    }
  }
  std::vector<float> z(lat * sequences);
  const auto rows = image_rows(pool, ids);
  model.encode_parallel(params, rows.data(), sequences, z.data(), parallel);
  std::vector<float> traj(lat * sequences * (steps + 1));
  const GruKernel kernel = make_gru_kernel(model.gru(), params);
  rollout(kernel, z.data(), sequences, actions, steps, traj.data(), parallel);

  NmiEval r;
  r.sequences = sequences;
  r.latent = lat;
  for (std::int64_t j = 0; j <= steps; ++j) {
    const std::span<const float> block(traj.data() + j * lat * sequences, lat * sequences);
    const std::span<const std::int32_t> truth(digits.data() + j * sequences, sequences);
    KMeansConfig kc = kmeans_config;
    kc.seed = kmeans_config.seed + static_cast<std::uint64_t>(j);
    const KMeansResult km = kmeans(block, lat, sequences, kc, parallel);
    r.nmi.push_back(normalized_mutual_information(km.labels, truth, norm));
    if (j <= 3) {
      r.latents.emplace_back(block.begin(), block.end());
      r.digits.emplace_back(truth.begin(), truth.end());
    }
  }
  return r;
}

void write_pca_png(const std::string& path, const NmiEval& e) {
  if (e.latents.empty()) throw InvalidArgument("write_pca_png: no latents to draw");
  const std::int64_t d = e.latent, n = e.sequences;
  // Principal axes of the encoded (step-0) latents.
  Eigen::Map<const Eigen::MatrixXf> x0(e.latents[0].data(), d, n);
  const Eigen::VectorXd mean = x0.cast<double>().rowwise().mean();
  const Eigen::MatrixXd centered = x0.cast<double>().colwise() - mean;
  const Eigen::MatrixXd cov = centered * centered.transpose() / std::max<std::int64_t>(1, n - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  const std::int64_t k = std::min<std::int64_t>(3, d);
  Eigen::MatrixXd axes(d, 3);
  axes.setZero();
  for (std::int64_t c = 0; c < k; ++c) axes.col(c) = eig.eigenvectors().col(d - 1 - c);
  // An oblique view of the 3 components: screen x = pc1 + 0.5 pc3, y = pc2 + 0.35 pc3.
  std::vector<Eigen::MatrixXd> screen;
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  for (const auto& l : e.latents) {
    Eigen::Map<const Eigen::MatrixXf> x(l.data(), d, n);
    const Eigen::MatrixXd p = axes.transpose() * (x.cast<double>().colwise() - mean);
    Eigen::MatrixXd s(2, n);
    s.row(0) = p.row(0) + 0.5 * p.row(2);
    s.row(1) = p.row(1) + 0.35 * p.row(2);
    if (screen.empty()) {
      lo_x = s.row(0).minCoeff(), hi_x = s.row(0).maxCoeff();
      lo_y = s.row(1).minCoeff(), hi_y = s.row(1).maxCoeff();
    }
    screen.push_back(s);
  }
  static const std::uint8_t palette[10][3] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  constexpr int kPanel = 360, kMargin = 24;
  Image img(2 * kPanel, 2 * kPanel + 20, 3, 255);
  const std::uint8_t black[3] = {0, 0, 0};
  const double sx = (kPanel - 2 * kMargin) / std::max(1e-9, hi_x - lo_x);
  const double sy = (kPanel - 2 * kMargin) / std::max(1e-9, hi_y - lo_y);
  for (std::size_t p = 0; p < screen.size(); ++p) {
    const int ox = static_cast<int>(p % 2) * kPanel, oy = static_cast<int>(p / 2) * kPanel;
    const std::string title = p == 0 ? "ENCODED" : "SIMULATED " + std::to_string(p);
    draw_text(img, ox + 8, oy + 6, title, black, 2);
    for (int t = 0; t < kPanel; ++t) {  // panel frame
      std::copy(black, black + 3, img.at(ox + t, oy + kPanel - 1));
      std::copy(black, black + 3, img.at(ox + kPanel - 1, oy + t));
    }
    for (std::int64_t i = 0; i < n; ++i) {
      // Points outside the step-0 range are clamped to the panel edge (drift shows up there).
      const int px = ox + kMargin +
                     std::clamp(static_cast<int>((screen[p](0, i) - lo_x) * sx), -kMargin + 1,
                                kPanel - kMargin - 3);
      const int py = oy + kPanel - kMargin -
                     std::clamp(static_cast<int>((screen[p](1, i) - lo_y) * sy), -kMargin + 22,
                                kPanel - kMargin - 3);
      const std::uint8_t* c = palette[e.digits[p][i] % 10];
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) std::copy(c, c + 3, img.at(px + dx, py + dy));
    }
  }
  // Legend: digit colours along the bottom.
  for (int dgt = 0; dgt < 10; ++dgt) {
    const int x = 8 + dgt * 44, y = 2 * kPanel + 4;
    for (int dy = 0; dy < 10; ++dy)
      for (int dx = 0; dx < 10; ++dx)
        std::copy(palette[dgt], palette[dgt] + 3, img.at(x + dx, y + dy));
    draw_text(img, x + 14, y + 2, std::to_string(dgt), black, 1);
  }
  write_png(path, img);
}

ModelEval evaluate_model(const WorldModel& model, const float* params, GameSource& source,
                         const ModelEvalOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ModelEval e;
  e.planner =
      evaluate_planner(model, params, source, o.games, kEvalGameSeed + o.seed, o.depth, o.parallel);
  if (o.nmi_sequences > 0)
    e.nmi = evaluate_nmi(model, params, source, o.nmi_sequences, o.nmi_steps, o.kmeans, o.norm,
                         o.nmi_seed, o.parallel);
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace shoal::wm
