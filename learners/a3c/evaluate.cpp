#include "learners/a3c/evaluate.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "core/rng.h"
#include "envs/monster_kong/codes.h"
#include "io/bitmap_font.h"
#include "io/png.h"
#include "learners/a3c/stride_stack.h"

namespace shoal::a3c {

nlohmann::json eval_env_config(const A3cConfig& cfg) {
  nlohmann::json env = cfg.env;
  // The evaluation protocol's action repeat and time limit apply to envs that have them.
  MakeOptions opt;
  opt.config = cfg.env;
  const nlohmann::json keys = make_env(cfg.env_id, opt)->spec().config;
  if (!keys.contains("action_repeat")) return env;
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

namespace {

// The strided stack of cfg.eval_stack_every, or none for 1. ConfigError for an observation that
// is not a stack of uint8 frames.
std::unique_ptr<StrideStack> stride_stack(const A3cConfig& cfg, const EnvSpec& spec,
                                          std::int64_t envs) {
  if (cfg.eval_stack_every <= 1) return nullptr;
  const ArraySpec& o = spec.observation;
  if (o.dtype != DType::UInt8 || o.shape.size() != 3 || o.shape[0] < 2)
    throw ConfigError(
        "a3c: config key 'eval_stack_every' = " + std::to_string(cfg.eval_stack_every) +
        " needs an observation that is a stack of uint8 frames (frames x H x W, "
        "e.g. MonsterKong-v0 with \"obs\": \"pixels\"); " +
        spec.id + "'s is " + o.name + " with " + std::to_string(o.shape.size()) + " dimensions");
  return std::make_unique<StrideStack>(envs, o.shape[0], o.shape[1] * o.shape[2],
                                       cfg.eval_stack_every);
}

}  // namespace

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
  const auto& keys = env->spec().info_keys;
  const auto has = [&](const char* k) {
    return std::find(keys.begin(), keys.end(), k) != keys.end();
  };
  const bool has_cause = has("cause");
  for (std::int64_t b = 0; b < episodes && has("level") && has("map"); ++b) {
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
  const std::unique_ptr<StrideStack> strided = stride_stack(cfg, env->spec(), episodes);
  std::vector<std::uint8_t> stack(strided ? row : 0);
  for (std::uint32_t t = 0; left > 0; ++t) {
    const std::byte* obs = env->observation_bytes().data();
    for (std::int64_t b = 0; b < episodes; ++b) {
      if (!strided) {
        model->encode(obs + b * row, x.col(b).data());
        continue;
      }
      // Only each env's first episode counts, so an autoreset env's stack may mix episodes.
      const auto* frames = reinterpret_cast<const std::uint8_t*>(obs + b * row);
      if (t == 0)
        strided->start(b, frames);
      else
        strided->push(b, frames);
      strided->write(b, stack.data());
      model->encode(reinterpret_cast<const std::byte*>(stack.data()), x.col(b).data());
    }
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
    // SameStep has already reset the ended envs: their episodes' info is in final_info.
    const auto causes = has_cause ? env->final_info("cause") : std::span<const std::int32_t>{};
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
      out[b].timed_out = trunc[b] && !term[b];
      if (has_cause) out[b].cause = causes[b];
    }
  }
  return out;
}

EpisodeEnds count_ends(std::span<const EpisodeOutcome> outcomes) {
  EpisodeEnds e;
  for (const EpisodeOutcome& o : outcomes) {
    if (o.success)
      ++e.won;
    else if (o.timed_out)
      ++e.time_limit;
    else if (o.cause == kKongBurnt)
      ++e.fire;
    else if (o.cause == kKongCaught)
      ++e.monster;
    else
      ++e.lost;
  }
  return e;
}

HeatMap action_heat_map(const A3cConfig& cfg, std::span<const float> params) {
  auto model = make_model(cfg);
  MakeOptions opt;
  opt.num_envs = 1;
  opt.autoreset = AutoresetMode::Disabled;
  opt.config = cfg.env;
  auto env = make_env(cfg.env_id, opt);
  env->reset(uint64_t{0});
  const CellProbe probe = env->probe_cells(0);
  HeatMap h;
  h.rows = env->spec().grid_rows;
  h.cols = env->spec().grid_cols;
  h.action_names = env->spec().action_names;
  h.tile_rgb = probe.tile_rgb;
  const std::int64_t cells = h.rows * h.cols;
  h.probs.assign(static_cast<std::size_t>(cells * model->num_actions()), -1.0f);

  // One observation per cell the agent can stand on, all through the policy as one batch.
  std::vector<std::int64_t> free_cells;
  for (std::int64_t c = 0; c < cells; ++c)
    if (probe.standable[c]) free_cells.push_back(c);
  const auto n = static_cast<std::int64_t>(free_cells.size());
  const std::size_t row = model->obs_row_bytes();
  nn::Matrix x(model->input_size(), n);
  for (std::int64_t k = 0; k < n; ++k)
    model->encode(probe.observations.data() + free_cells[k] * row, x.col(k).data());
  PolicyCache cache;
  // A recurrent policy sees each placement as the first step of an episode (zero state).
  const nn::Matrix zero = nn::Matrix::Zero(model->policy().hidden(), n);
  model->policy().forward(params.data(), x, cache, &zero, &zero);
  for (std::int64_t k = 0; k < n; ++k)
    for (std::int64_t a = 0; a < model->num_actions(); ++a)
      h.probs[free_cells[k] * model->num_actions() + a] = std::exp(cache.log_probs(a, k));
  return h;
}

namespace {

// The "hot" colour map: black -> red -> yellow -> white over p in [0, 1].
void hot(float p, std::uint8_t* rgb) {
  const float v = std::clamp(p, 0.0f, 1.0f) * 3.0f;
  rgb[0] = static_cast<std::uint8_t>(255 * std::clamp(v, 0.0f, 1.0f));
  rgb[1] = static_cast<std::uint8_t>(255 * std::clamp(v - 1.0f, 0.0f, 1.0f));
  rgb[2] = static_cast<std::uint8_t>(255 * std::clamp(v - 2.0f, 0.0f, 1.0f));
}

void fill(Image& img, int32_t x0, int32_t y0, int32_t w, int32_t h, const std::uint8_t* rgb) {
  for (int32_t y = y0; y < y0 + h; ++y)
    for (int32_t x = x0; x < x0 + w; ++x) {
      std::uint8_t* px = img.at(x, y);
      px[0] = rgb[0], px[1] = rgb[1], px[2] = rgb[2];
    }
}

}  // namespace

void write_heat_map_png(const std::string& path, const HeatMap& h) {
  constexpr int32_t kPx = 12, kGap = 6, kTitle = 14, kBar = 12, kBarGap = 10;
  constexpr std::uint8_t kInk[3] = {0, 0, 0};
  const auto actions = static_cast<int32_t>(h.action_names.size());
  const auto w = static_cast<int32_t>(h.cols) * kPx, hh = static_cast<int32_t>(h.rows) * kPx;
  const int32_t scale_x = actions * (w + kGap) + kBarGap;
  const int32_t width = scale_x + kBar + 4 + text_width("1.0") + 2;
  Image img(width, kTitle + hh, 3, 255);
  for (int32_t a = 0; a < actions; ++a) {
    const int32_t x0 = a * (w + kGap);
    draw_text(img, x0 + (w - text_width(h.action_names[a])) / 2, 3, h.action_names[a], kInk);
    for (int32_t r = 0; r < h.rows; ++r)
      for (int32_t c = 0; c < h.cols; ++c) {
        const std::int64_t cell = r * h.cols + c;
        const float p = h.probs[cell * actions + a];
        std::uint8_t rgb[3];
        if (p >= 0)
          hot(p, rgb);
        else
          std::copy_n(&h.tile_rgb[3 * cell], 3, rgb);
        fill(img, x0 + c * kPx, kTitle + r * kPx, kPx, kPx, rgb);
      }
  }
  // The scale: p = 1 at the top, 0 at the bottom, labelled at both ends and the middle.
  for (int32_t y = 0; y < hh; ++y) {
    std::uint8_t rgb[3];
    hot(1.0f - static_cast<float>(y) / static_cast<float>(std::max(1, hh - 1)), rgb);
    fill(img, scale_x, kTitle + y, kBar, 1, rgb);
  }
  const int32_t label_x = scale_x + kBar + 3;
  draw_text(img, label_x, kTitle, "1.0", kInk);
  draw_text(img, label_x, kTitle + (hh - kGlyphHeight) / 2, "0.5", kInk);
  draw_text(img, label_x, kTitle + hh - kGlyphHeight, "0.0", kInk);
  draw_text(img, scale_x - 2, 3, "P", kInk);
  write_png(path, img);
}

}  // namespace shoal::a3c
