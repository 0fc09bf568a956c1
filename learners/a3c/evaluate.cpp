#include "learners/a3c/evaluate.h"

#include <cmath>

#include "batch_envs/monster_kong_env.h"
#include "batch_envs/registry.h"
#include "io/png.h"
#include "kernels/error.h"
#include "kernels/monster_kong_batch.h"
#include "kernels/rng.h"

namespace shoal::a3c {

nlohmann::json eval_env_config(const A3cConfig& cfg) {
  nlohmann::json env = cfg.env;
  if (cfg.env_id != "MonsterKong-v0") return env;  // the protocol's keys are Monster Kong's
  if (cfg.eval_action_repeat > 0) env["action_repeat"] = cfg.eval_action_repeat;
  if (cfg.eval_max_episode_steps > 0) env["max_episode_steps"] = cfg.eval_max_episode_steps;
  return env;
}

EvalResult evaluate_policy(const A3cConfig& cfg, std::span<const float> params,
                           std::int64_t episodes, std::uint64_t seed) {
  const auto outcomes = evaluate_episodes(cfg, params, eval_env_config(cfg), episodes, seed);
  EvalResult r;
  r.episodes = episodes;
  double lengths = 0;
  for (const auto& o : outcomes) {
    r.successes += o.success;
    lengths += o.length;
  }
  r.mean_length = lengths / static_cast<double>(episodes);
  return r;
}

std::vector<EpisodeOutcome> evaluate_episodes(const A3cConfig& cfg, std::span<const float> params,
                                              const nlohmann::json& env_config,
                                              std::int64_t episodes, std::uint64_t seed) {
  auto model = make_model(cfg);
  if (static_cast<std::int64_t>(params.size()) != model->layout().size())
    throw InvalidArgument("evaluate_policy: " + std::to_string(params.size()) +
                          " parameters for a model of " + std::to_string(model->layout().size()));
  MakeOptions opt;
  opt.num_envs = episodes;
  opt.autoreset = AutoresetMode::SameStep;  // ended envs go on; only their first episode counts
  opt.config = env_config;
  auto env = make_env(cfg.env_id, opt);
  env->reset(seed);
  // Which level (or map) each env's first episode plays, read before any autoreset.
  std::vector<EpisodeOutcome> out(static_cast<std::size_t>(episodes));
  const bool kong = cfg.env_id == "MonsterKong-v0";
  for (std::int64_t b = 0; b < episodes && kong; ++b) {
    const std::int32_t level = env->info("level")[b];
    out[b].group = level >= 0 ? level : env->info("map")[b];
  }
  const std::size_t row = model->obs_row_bytes();
  nn::Matrix x(model->input_size(), episodes);
  nn::Matrix h = nn::Matrix::Zero(model->policy().hidden(), episodes), c = h;
  PolicyCache cache;
  std::vector<std::uint8_t> finished(static_cast<std::size_t>(episodes), 0);
  std::vector<std::int32_t> actions(static_cast<std::size_t>(episodes), 0);
  std::int64_t left = episodes;
  for (std::uint32_t t = 0; left > 0; ++t) {
    const std::byte* obs = env->observation_bytes().data();
    for (std::int64_t b = 0; b < episodes; ++b) model->encode(obs + b * row, x.col(b).data());
    model->policy().forward(params.data(), x, cache, &h, &c);
    if (model->policy().recurrent()) {
      h = cache.lstm.h;
      c = cache.lstm.c;
    }
    CounterRng rng(seed, 0xE7A1u, t, RngStream::Policy);
    for (std::int64_t b = 0; b < episodes; ++b) {
      const float u = rng.uniform_float();
      float acc = 0;
      std::int32_t a = static_cast<std::int32_t>(model->num_actions() - 1);
      for (std::int64_t j = 0; j < model->num_actions(); ++j) {
        acc += std::exp(cache.log_probs(j, b));
        if (u < acc) {
          a = static_cast<std::int32_t>(j);
          break;
        }
      }
      actions[b] = a;
    }
    env->step(actions);
    const auto term = env->terminated(), trunc = env->truncated();
    const auto rew = env->reward();
    for (std::int64_t b = 0; b < episodes; ++b) {
      if (term[b] || trunc[b]) {
        h.col(b).setZero();
        c.col(b).setZero();
      }
      if (finished[b] || !(term[b] || trunc[b])) continue;
      finished[b] = 1;
      --left;
      out[b].success = term[b] && rew[b] > 0;
      out[b].length = env->episode_length()[b];
    }
  }
  return out;
}

HeatMap action_heat_map(const A3cConfig& cfg, std::span<const float> params) {
  if (cfg.env_id != "MonsterKong-v0")
    throw InvalidArgument("action_heat_map: needs MonsterKong-v0, got " + cfg.env_id);
  auto model = make_model(cfg);
  const EnvSpec spec = monster_kong_spec(cfg.env);
  const MonsterKongModel kong = build_monster_kong_model(spec);
  const KongLayout& l = kong.layouts[0];
  HeatMap h;
  h.rows = l.rows;
  h.cols = l.cols;
  h.codes = l.codes;
  const std::int64_t cells = h.rows * h.cols;
  h.probs.assign(static_cast<std::size_t>(cells * model->num_actions()), -1.0f);

  // One observation per free cell, all through the policy as one batch.
  std::vector<std::int64_t> free_cells;
  for (std::int64_t c = 0; c < cells; ++c)
    if (l.codes[c] == kKongEmpty || l.codes[c] == kKongPlayer) free_cells.push_back(c);
  const auto n = static_cast<std::int64_t>(free_cells.size());
  std::vector<std::uint8_t> row(kong.obs_row_bytes());
  nn::Matrix x(model->input_size(), n);
  const std::size_t monsters = l.monster_cells.size();
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t c = free_cells[k];
    KongBody b;
    b.x = kong_cell_centre(static_cast<std::int32_t>(c % l.cols));
    b.y = kong_cell_centre(static_cast<std::int32_t>(c / l.cols));
    b.alive = monsters >= 32 ? ~0u : (1u << monsters) - 1u;
    b.princess_left =
        kong_box_origin(kong_cell_centre(l.princess_cell % l.cols), kong.params.princess_w);
    b.princess_top =
        kong_box_origin(kong_cell_centre(l.princess_cell / l.cols), kong.params.princess_h);
    kong_write_full_obs(kong, l, 0, b, row.data());
    model->encode(reinterpret_cast<const std::byte*>(row.data()), x.col(k).data());
  }
  PolicyCache cache;
  // A recurrent policy sees each placement as the first step of an episode (zero state).
  const nn::Matrix zero = nn::Matrix::Zero(model->policy().hidden(), n);
  model->policy().forward(params.data(), x, cache, &zero, &zero);
  for (std::int64_t k = 0; k < n; ++k)
    for (std::int64_t a = 0; a < model->num_actions(); ++a)
      h.probs[free_cells[k] * model->num_actions() + a] = std::exp(cache.log_probs(a, k));
  return h;
}

void write_heat_map_png(const std::string& path, const HeatMap& h) {
  constexpr int32_t kPx = 12, kGap = 6;
  const auto actions =
      static_cast<int32_t>(h.probs.size() / static_cast<std::size_t>(h.rows * h.cols));
  const auto w = static_cast<int32_t>(h.cols) * kPx, hh = static_cast<int32_t>(h.rows) * kPx;
  Image img(actions * w + (actions - 1) * kGap, hh, 3, 255);
  for (int32_t a = 0; a < actions; ++a)
    for (int32_t r = 0; r < h.rows; ++r)
      for (int32_t c = 0; c < h.cols; ++c) {
        const std::int64_t cell = r * h.cols + c;
        const float p = h.probs[cell * actions + a];
        const std::uint8_t code = h.codes[cell];
        std::uint8_t rgb[3];
        if (p >= 0) {
          // "hot" colour map: black -> red -> yellow -> white.
          const float v = std::clamp(p, 0.0f, 1.0f) * 3.0f;
          rgb[0] = static_cast<std::uint8_t>(255 * std::clamp(v, 0.0f, 1.0f));
          rgb[1] = static_cast<std::uint8_t>(255 * std::clamp(v - 1.0f, 0.0f, 1.0f));
          rgb[2] = static_cast<std::uint8_t>(255 * std::clamp(v - 2.0f, 0.0f, 1.0f));
        } else if (kong_is_wall_code(code)) {
          rgb[0] = 40, rgb[1] = 60, rgb[2] = 160;
        } else if (code == kKongLadder) {
          rgb[0] = 40, rgb[1] = 160, rgb[2] = 60;
        } else if (code == kKongFire) {
          rgb[0] = 255, rgb[1] = 120, rgb[2] = 0;
        } else if (code == kKongMonster) {
          rgb[0] = 200, rgb[1] = 0, rgb[2] = 200;
        } else {
          rgb[0] = 0, rgb[1] = 200, rgb[2] = 220;
        }
        for (int32_t y = 0; y < kPx; ++y)
          for (int32_t x = 0; x < kPx; ++x) {
            std::uint8_t* px = img.at(a * (w + kGap) + c * kPx + x, r * kPx + y);
            px[0] = rgb[0], px[1] = rgb[1], px[2] = rgb[2];
          }
      }
  write_png(path, img);
}

}  // namespace shoal::a3c
