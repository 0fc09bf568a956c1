#include "learners/world_model/planner.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "learners/world_model/fast_math.h"
#include "learners/world_model/fixed_gemm.h"

namespace shoal::wm {

BfsPlanner::BfsPlanner(const WorldModel& model, const float* params, std::int64_t depth)
    : model_(model), params_(params), depth_(depth), kernel_(make_gru_kernel(model.gru(), params)) {
  if (depth < 1 || depth > 8)
    throw InvalidArgument("BfsPlanner: depth " + std::to_string(depth) + " is out of range [1, 8]");
  nodes_ = 0;
  std::int64_t level = 1;
  for (std::int64_t d = 1; d <= depth; ++d) nodes_ += (level *= model.shape().num_actions);
}

void BfsPlanner::goal_term(const float* goal_latent, float* out) const {
  // G's first layer on concat(latent, goal) splits into W[:, :H] latent + (W[:, H:] goal + b);
  // the second half is the same for every node of one game.
  const auto& w = model_.goal_fc1().weight();
  const auto& b = model_.goal_fc1().bias();
  const std::int64_t m = w.rows, lat = model_.shape().latent;
  fixed_gemm(params_ + w.offset + lat * m, m, lat, m, goal_latent, lat, 1, out, m);
  for (std::int64_t i = 0; i < m; ++i) out[i] += params_[b.offset + i];
}

void BfsPlanner::goal_logits(const float* latents, std::int64_t n, const float* term, float* out,
                             std::vector<float>& scratch) const {
  const auto& w1 = model_.goal_fc1().weight();
  const auto& w2 = model_.goal_fc2().weight();
  const float b2 = params_[model_.goal_fc2().bias().offset];
  const std::int64_t m = w1.rows, lat = model_.shape().latent;
  if (static_cast<std::int64_t>(scratch.size()) < m * n) scratch.resize(m * n);
  fixed_gemm(params_ + w1.offset, m, lat, m, latents, lat, n, scratch.data(), m);
  const float* v = params_ + w2.offset;
  constexpr int kLanes = 16;
  for (std::int64_t j = 0; j < n; ++j) {
    float* hcol = scratch.data() + j * m;
    // ELU, then the dot product with G's output weights in 16 fixed partial sums (vectorisable
    // and independent of the batch), reduced pairwise.
    for (std::int64_t i = 0; i < m; ++i) {
      const float x = hcol[i] + term[i];
      hcol[i] = x > 0 ? x : exp_poly(x) - 1.0f;
    }
    float acc[kLanes] = {};
    std::int64_t i = 0;
    for (; i + kLanes <= m; i += kLanes)
      for (int l = 0; l < kLanes; ++l) acc[l] = std::fma(v[i + l], hcol[i + l], acc[l]);
    for (int l = 0; i < m; ++i, ++l) acc[l] = std::fma(v[i], hcol[i], acc[l]);
    for (int width = kLanes / 2; width >= 1; width /= 2)
      for (int l = 0; l < width; ++l) acc[l] += acc[l + width];
    out[j] = acc[0] + b2;
  }
}

PlanBatch BfsPlanner::plan(const float* latents, const float* goal_latents, std::int64_t batch,
                           const ParallelConfig& parallel) const {
  const std::int64_t lat = model_.shape().latent, na = model_.shape().num_actions;
  const std::int64_t m = model_.goal_fc1().weight().rows;
  PlanBatch out;
  out.depth = depth_;
  out.actions.assign(batch * depth_, -1);
  out.length.assign(batch, 0);
  out.prob.assign(batch, 0.0f);
  parallel_for(batch, {parallel.threads, 1}, [&](std::int64_t begin, std::int64_t end) {
    std::vector<float> level(lat), next, logits, scratch, term(m);
    RolloutScratch rs;
    for (std::int64_t g = begin; g < end; ++g) {
      goal_term(goal_latents + g * lat, term.data());
      std::copy(latents + g * lat, latents + (g + 1) * lat, level.begin());
      float best = -std::numeric_limits<float>::infinity();
      std::int64_t best_depth = 0, best_index = 0, width = 1;
      for (std::int64_t d = 1; d <= depth_; ++d) {
        next.resize(lat * width * na);
        gru_expand(kernel_, level.data(), width, next.data(), rs);
        width *= na;
        logits.resize(width);
        goal_logits(next.data(), width, term.data(), logits.data(), scratch);
        for (std::int64_t k = 0; k < width; ++k)
          if (logits[k] > best) {
            best = logits[k];
            best_depth = d;
            best_index = k;
          }
        level.swap(next);
      }
      // Node k at depth d: its actions are the base-A digits of k, first action most significant.
      for (std::int64_t d = best_depth - 1, k = best_index; d >= 0; --d, k /= na)
        out.actions[g * depth_ + d] = static_cast<std::int32_t>(k % na);
      out.length[g] = static_cast<std::int32_t>(best_depth);
      out.prob[g] = 1.0f / (1.0f + std::exp(-best));
    }
  });
  return out;
}

}  // namespace shoal::wm
