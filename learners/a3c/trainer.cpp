#include "learners/a3c/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "core/rng.h"
#include "learners/a3c/a3c_loss.h"
#include "learners/nn/checkpoint.h"
#include "learners/nn/optimizers.h"

namespace shoal::a3c {

using nn::Matrix;

namespace {

// The bytes of one step's activations that the policy's backward pass reads.
std::int64_t step_cache_bytes(const PolicyCache& c) {
  std::int64_t floats = c.hidden.size();
  for (const Matrix& m : c.enc.out) floats += m.size();
  return floats * static_cast<std::int64_t>(sizeof(float));
}

// The most bytes of activations one batched backward pass gathers. The MLP's are 2 KB per env
// and step, so a sync rollout (8 envs x 20 steps) goes in two chunks, 4-7% faster than step by
// step. The conv encoder's were 333 KB with the im2col matrices, and chunks of 1-4 MB measured
// no faster at 16 x 1 and a whole 2 x 32 rollout (213 MB) 25% slower (docs/a3c.md, "Throughput
// of the small networks"); with the direct conv kernels they are 78 KB (the layer outputs), so a
// feed-forward conv policy goes 3 env-steps at a time.
constexpr std::int64_t kBackwardChunkBytes = 256 << 10;

}  // namespace

// One asynchronous worker: its envs, its model copy, its optimizer and every buffer of an update
// (sized once; an update of the same shape allocates nothing new).
struct Trainer::Worker {
  Worker(Trainer& owner, std::int64_t index)
      : trainer(owner),
        cfg(owner.cfg_),
        index(index),
        model(make_model(owner.cfg_)),
        envs(cfg.envs_per_worker),
        steps(cfg.rollout),
        adam(owner.model_->layout().size(),
             nn::AdamConfig{static_cast<float>(cfg.lr), 0.9f, 0.999f, 1e-8f}),
        local(static_cast<std::size_t>(owner.model_->layout().size())),
        grads(local.size()),
        caches(static_cast<std::size_t>(steps)) {
    MakeOptions opt;
    opt.num_envs = envs;
    opt.autoreset = AutoresetMode::SameStep;
    opt.config = cfg.env;
    env = make_env(cfg.env_id, opt);  // one thread inside: the workers are the parallelism
    const auto n = static_cast<std::size_t>(steps * envs);
    actions.resize(n);
    rewards.resize(n);
    dones.resize(n);
    returns.resize(n);
    bootstrap.resize(static_cast<std::size_t>(envs));
    first.resize(n);
    second.resize(n);
    obs.setZero(model->input_size(), (steps + 2) * envs);
    const std::int64_t h = model->policy().hidden();
    h_cur.setZero(h, envs);
    c_cur.setZero(h, envs);
    reset_envs();
  }

  // The seed of env 0 of this worker's batch (env b gets seed + b) in a generation: a resume
  // from a checkpoint without env state starts a new generation, i.e. fresh seeds.
  std::uint64_t env_seed() const {
    return (cfg.seed * 1000003ull + generation * 7919ull) * 4096ull +
           static_cast<std::uint64_t>(index) * envs;
  }

  // Starts every env of this worker in its current generation.
  void reset_envs() {
    env->reset(env_seed());
    encode_rows(env->observation_bytes().data(), 0);
    h_cur.setZero();
    c_cur.setZero();
  }

  // Puts every env where save() found it (BatchEnv::load_state) and encodes its observation.
  void restore_envs(std::span<const std::byte> state) {
    env->load_state(state);
    encode_rows(env->observation_bytes().data(), 0);
  }

  void encode_rows(const std::byte* rows, std::int64_t first_col) {
    const std::size_t row = model->obs_row_bytes();
    for (std::int64_t b = 0; b < envs; ++b)
      model->encode(rows + b * row, obs.col(first_col + b).data());
  }

  // What the acting stage hands to the rest of an update.
  struct Rollout {
    std::int64_t T = 0;  // steps taken (less than `steps` when cut at an episode end)
    double ep_returns = 0;
    std::int64_t ep_count = 0;
  };
  struct IcmStats {
    double intrinsic_mean = 0, inverse = 0, forward = 0;
  };

  // One rollout and one shared update, in four stages: act, ICM pass, A3C loss and backward
  // pass, clip and apply (plus the statistics).
  void update() {
    nn::load_shared(trainer.shared_.data(), local.span());
    const float* p = local.data();
    const Rollout r = act(p);
    const std::int64_t base = place_terminal_columns(r.T);
    grads.fill(0.0f);
    const IcmStats icm = icm_pass(p, r.T, base);
    const A3cLossParts parts = policy_backward(p, r.T);
    const GradNorms norms = clip_and_apply();
    // The last observation starts the next rollout.
    obs.leftCols(envs) = obs.middleCols(r.T * envs, envs);
    trainer.steps_.fetch_add(r.T * envs, std::memory_order_relaxed);
    record_update(r, icm, parts, norms);
  }

  // Acting: batched inference over the sub-batch, one env step per rollout step, for `steps`
  // steps or (cut_at_episode_end) up to the first episode end; then the bootstrap values.
  Rollout act(const float* p) {
    PolicyNet& policy = model->policy();
    // The parameters stay the same for the whole rollout: the encoder's weight is packed for
    // GEMM once instead of at each of its steps (docs/a3c.md, "Packed acting weights").
    policy.pack_acting(p);
    final_rows.clear();
    Rollout r;
    r.T = steps;
    for (std::int64_t t = 0; t < steps; ++t) {
      policy.forward(p, obs.middleCols(t * envs, envs), caches[t], &h_cur, &c_cur, true);
      if (policy.recurrent()) {
        h_cur = caches[t].lstm.h;
        c_cur = caches[t].lstm.c;
      }
      sample_actions(caches[t].log_probs, t);
      env->step(std::span<const std::int32_t>(actions.data() + t * envs, envs));
      encode_rows(env->observation_bytes().data(), (t + 1) * envs);
      if (record_step(t, r) && cfg.cut_at_episode_end) {
        r.T = t + 1;
        break;
      }
    }
    // Bootstrap values of the observation after the rollout.
    policy.forward(p, obs.middleCols(r.T * envs, envs), boot_cache, &h_cur, &c_cur, true);
    for (std::int64_t b = 0; b < envs; ++b) bootstrap[b] = boot_cache.value(0, b);
    return r;
  }

  // Samples each env's action of step t from the policy (inverse CDF of one uniform).
  void sample_actions(const Matrix& log_probs, std::int64_t t) {
    const std::int64_t a_count = model->num_actions();
    CounterRng rng(cfg.seed, static_cast<std::uint32_t>(index), act_counter++, RngStream::Policy);
    for (std::int64_t b = 0; b < envs; ++b) {
      const float u = rng.uniform_float();
      float acc = 0;
      std::int32_t a = static_cast<std::int32_t>(a_count - 1);
      for (std::int64_t j = 0; j < a_count; ++j) {
        acc += std::exp(log_probs(j, b));
        if (u < acc) {
          a = static_cast<std::int32_t>(j);
          break;
        }
      }
      actions[t * envs + b] = a;
    }
  }

  // Rewards, episode ends and the episodes' bookkeeping of step t; true when an episode ended.
  bool record_step(std::int64_t t, Rollout& r) {
    const auto rew = env->reward();
    const auto term = env->terminated();
    const auto trunc = env->truncated();
    const std::byte* fin = env->final_observation_bytes().data();
    const std::size_t row = model->obs_row_bytes();
    bool ended = false;
    for (std::int64_t b = 0; b < envs; ++b) {
      const std::size_t i = static_cast<std::size_t>(t * envs + b);
      const float clip = static_cast<float>(cfg.reward_clip);
      rewards[i] = std::clamp(rew[b], -clip, clip);
      // A time limit also ends the sum (as the reference does); the next obs is a reset one.
      dones[i] = term[b] | trunc[b];
      first[i] = static_cast<std::int64_t>(i);
      second[i] = static_cast<std::int64_t>(i) + envs;
      if (!dones[i]) continue;
      ended = true;
      // A new episode starts from a zero LSTM state.
      h_cur.col(b).setZero();
      c_cur.col(b).setZero();
      trainer.record_episode(term[b] && rew[b] > 0);
      r.ep_returns += env->episode_return()[b];
      ++r.ep_count;
      // The ICM's next state of a terminal step is the terminal observation, kept aside.
      // Stored after the rollout's own columns; the matrix grows (keeping its contents)
      // in whole sub-batches when a rollout has more episode ends than ever before.
      const auto col = (steps + 1) * envs + static_cast<std::int64_t>(final_rows.size());
      final_rows.push_back(static_cast<std::int64_t>(i));
      if (col >= obs.cols()) {
        // The new columns must not hold garbage: the ICM's padded block encodes them, and the
        // weight gradient multiplies their zero output gradient by them (0 * NaN = NaN). A
        // reused heap block (a second trainer in one process) made pre-trainings diverge.
        obs.conservativeResize(obs.rows(), obs.cols() + envs);
        obs.rightCols(envs).setZero();
      }
      model->encode(fin + b * row, obs.col(col).data());
    }
    return ended;
  }

  // A cut rollout's terminal observations move up to follow its own columns; returns the
  // column of the first one.
  std::int64_t place_terminal_columns(std::int64_t T) {
    const std::int64_t base = (T + 1) * envs;
    const auto finals = static_cast<std::int64_t>(final_rows.size());
    if (T < steps)
      for (std::int64_t k = 0; k < finals; ++k) obs.col(base + k) = obs.col((steps + 1) * envs + k);
    return base;
  }

  // The ICM's forward and backward pass over all observations of the rollout plus the terminal
  // ones at once; adds the intrinsic rewards and writes the ICM's gradient.
  IcmStats icm_pass(const float* p, std::int64_t T, std::int64_t base) {
    IcmStats s;
    IcmNet* icm = model->icm();
    if (!icm) return s;
    const std::int64_t n = T * envs;
    const auto un = static_cast<std::size_t>(n);
    const auto finals = static_cast<std::int64_t>(final_rows.size());
    // The terminal block is padded to whole sub-batches, at least one: the ICM's activations
    // then keep one size (a rollout rarely ends more than `envs` episodes), since reallocating
    // them (tens of MB for the conv encoder) costs page faults on every update.
    const std::int64_t pad = std::max<std::int64_t>(envs, (finals + envs - 1) / envs * envs);
    for (std::int64_t k = 0; k < finals; ++k) second[final_rows[k]] = base + k;
    // Unused padding columns hold stale data; they are encoded but no transition uses them.
    const IcmOutput out =
        icm->run(p, obs.leftCols(base + pad), std::span<const std::int64_t>(first.data(), un),
                 std::span<const std::int64_t>(second.data(), un),
                 std::span<const std::int32_t>(actions.data(), un), grads.data());
    for (std::size_t i = 0; i < un; ++i) {
      rewards[i] += out.intrinsic[i];
      s.intrinsic_mean += out.intrinsic[i];
    }
    s.intrinsic_mean /= static_cast<double>(n);
    s.inverse = out.inverse_loss;
    s.forward = out.forward_loss;
    return s;
  }

  // n-step returns, then the policy's backward pass step by step over the cached activations,
  // in reverse order so the LSTM core's gradient flows back through time; it is cut where an
  // episode ended (the next step started from a zero state) and at the rollout's start.
  A3cLossParts policy_backward(const float* p, std::int64_t T) {
    PolicyNet& policy = model->policy();
    const std::int64_t n = T * envs;
    const auto un = static_cast<std::size_t>(n);
    n_step_returns(std::span<const float>(rewards.data(), un),
                   std::span<const std::uint8_t>(dones.data(), un), bootstrap, T, envs,
                   static_cast<float>(cfg.gamma), std::span<float>(returns.data(), un));
    A3cLossParts parts;
    if (!policy.recurrent()) {
      feed_forward_backward(p, T, n, parts);
      return parts;
    }
    dh_carry.setZero(h_cur.rows(), envs);
    dc_carry.setZero(c_cur.rows(), envs);
    for (std::int64_t t = T; t-- > 0;) {
      step_loss(t, n, parts);
      policy.backward(p, obs.middleCols(t * envs, envs), caches[t], dlogits, dvalue, grads.data(),
                      &dh_carry, &dc_carry);
      if (policy.recurrent() && t > 0)
        for (std::int64_t b = 0; b < envs; ++b)
          if (dones[static_cast<std::size_t>((t - 1) * envs + b)]) {
            dh_carry.col(b).setZero();
            dc_carry.col(b).setZero();
          }
    }
    return parts;
  }

  // The heads' loss gradients of step t (of a rollout of n agent steps) into dlogits and dvalue,
  // its loss terms added to parts.
  void step_loss(std::int64_t t, std::int64_t n, A3cLossParts& parts) {
    const std::size_t o = static_cast<std::size_t>(t * envs);
    a3c_step_loss(caches[t].log_probs, caches[t].value,
                  std::span<const std::int32_t>(actions.data() + o, envs),
                  std::span<const float>(returns.data() + o, envs), n,
                  static_cast<float>(cfg.value_coef), static_cast<float>(cfg.entropy_coef), parts,
                  dlogits, dvalue, dlogp);
  }

  // Without an LSTM the steps do not depend on each other: the heads' gradients of every step,
  // then the backward pass over chunks of consecutive steps, each gathered into one batch whose
  // GEMMs are as many times wider than a step's. A chunk's activations stay within
  // kBackwardChunkBytes, so that they stay in cache. The losses are taken in the LSTM loop's
  // order.
  void feed_forward_backward(const float* p, std::int64_t T, std::int64_t n, A3cLossParts& parts) {
    const std::int64_t a_count = model->num_actions();
    dlogits_all.resize(a_count, n);
    dvalue_all.resize(1, n);
    for (std::int64_t t = T; t-- > 0;) {
      step_loss(t, n, parts);
      dlogits_all.middleCols(t * envs, envs) = dlogits;
      dvalue_all.middleCols(t * envs, envs) = dvalue;
    }
    const std::int64_t chunk = std::clamp<std::int64_t>(
        kBackwardChunkBytes / std::max<std::int64_t>(1, step_cache_bytes(caches[0])), 1, T);
    for (std::int64_t t1 = T; t1 > 0;) {
      const std::int64_t t0 = std::max<std::int64_t>(0, t1 - chunk), cols = (t1 - t0) * envs;
      dlogits = dlogits_all.middleCols(t0 * envs, cols);
      dvalue = dvalue_all.middleCols(t0 * envs, cols);
      PolicyCache* batch = &caches[t0];
      if (t1 - t0 > 1) {
        gather_caches(
            std::span<const PolicyCache>(caches.data() + t0, static_cast<std::size_t>(t1 - t0)),
            rollout_cache);
        batch = &rollout_cache;
      }
      model->policy().backward(p, obs.middleCols(t0 * envs, cols), *batch, dlogits, dvalue,
                               grads.data());
      t1 = t0;
    }
  }

  // Both losses are means over the rollout; the reference scales them by 20 and clips the
  // policy and ICM gradients each on its own. Then the Hogwild Adam step on the shared array.
  GradNorms clip_and_apply() {
    const GradNorms norms = scale_and_clip(
        grads.span(), static_cast<std::size_t>(model->policy_size()),
        static_cast<float>(cfg.loss_scale), static_cast<float>(cfg.grad_clip), cfg.clip);
    adam.step_shared(trainer.shared_.data(), grads.span());
    return norms;
  }

  void record_update(const Rollout& r, const IcmStats& icm, const A3cLossParts& parts,
                     const GradNorms& norms) {
    std::lock_guard<std::mutex> lock(trainer.mutex_);
    auto& in = trainer.interval_;
    in.returns += r.ep_returns;
    in.episodes += static_cast<double>(r.ep_count);
    in.policy += parts.policy;
    in.value += parts.value;
    in.entropy += parts.entropy;
    in.inverse += icm.inverse;
    in.forward += icm.forward;
    in.intrinsic += icm.intrinsic_mean;
    in.grad_norm += norms.policy;
    in.icm_grad_norm += norms.icm;
    in.updates += 1;
    ++trainer.updates_;
  }

  void run(std::int64_t max_steps) {
    while (!trainer.stop_.load(std::memory_order_relaxed) &&
           trainer.steps_.load(std::memory_order_relaxed) < max_steps)
      update();
  }

  Trainer& trainer;
  const A3cConfig& cfg;
  std::int64_t index;
  std::unique_ptr<A3cModel> model;
  std::int64_t envs, steps;
  nn::Adam adam;
  // 64-byte aligned (see Trainer::shared_).
  AlignedBuffer<float> local, grads;
  std::unique_ptr<BatchEnv> env;
  std::vector<PolicyCache> caches;
  PolicyCache boot_cache;
  PolicyCache rollout_cache;  // the feed-forward steps of a rollout, gathered for the backward pass
  std::vector<std::int32_t> actions;
  std::vector<float> rewards, returns, bootstrap;
  std::vector<std::uint8_t> dones;
  std::vector<std::int64_t> first, second, final_rows;
  Matrix obs, dlogits, dvalue, dlogp, h_cur, c_cur, dh_carry, dc_carry, dlogits_all, dvalue_all;
  std::uint32_t act_counter = 0;
  std::uint64_t generation = 0;
};

Trainer::Trainer(const A3cConfig& cfg) : cfg_(cfg), model_(make_model(cfg)) {
  const std::vector<float> init = model_->initial_params(cfg.seed);
  shared_ = AlignedBuffer<float>(init.size());
  std::copy(init.begin(), init.end(), shared_.data());
  for (std::int64_t w = 0; w < cfg.workers; ++w)
    workers_.push_back(std::make_unique<Worker>(*this, w));
}

Trainer::~Trainer() = default;

void Trainer::set_params(std::span<const float> params) {
  if (params.size() != shared_.size())
    throw InvalidArgument("Trainer::set_params: " + std::to_string(params.size()) +
                          " values for a model of " + std::to_string(shared_.size()));
  std::copy(params.begin(), params.end(), shared_.data());
}

void Trainer::record_episode(bool success) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++episodes_;
  successes_ += success;
  window_.push_back(success);
  window_sum_ += success;
  if (static_cast<std::int64_t>(window_.size()) > cfg_.success_window) {
    window_sum_ -= window_.front();
    window_.pop_front();
  }
  if (converged_at_ < 0 && static_cast<std::int64_t>(window_.size()) == cfg_.success_window &&
      static_cast<double>(window_sum_) >= threshold_ * cfg_.success_window) {
    converged_at_ = steps_.load(std::memory_order_relaxed);
    // The workers stop at their next update boundary, not when the reporting thread looks.
    if (stop_at_convergence_) stop_.store(true);
  }
}

TrainProgress Trainer::progress() const {
  std::lock_guard<std::mutex> lock(mutex_);
  TrainProgress p;
  p.steps = steps_.load(std::memory_order_relaxed);
  p.episodes = episodes_;
  p.successes = successes_;
  p.updates = updates_;
  p.window_fill = static_cast<std::int64_t>(window_.size());
  p.running_success = window_.empty() ? 0.0 : static_cast<double>(window_sum_) / window_.size();
  p.converged_at = converged_at_;
  const double u = std::max(1.0, interval_.updates);
  p.mean_return = interval_.episodes > 0 ? interval_.returns / interval_.episodes : 0.0;
  p.policy_loss = interval_.policy / u;
  p.value_loss = interval_.value / u;
  p.entropy = interval_.entropy / u;
  p.inverse_loss = interval_.inverse / u;
  p.forward_loss = interval_.forward / u;
  p.intrinsic = interval_.intrinsic / u;
  p.grad_norm = interval_.grad_norm / u;
  p.icm_grad_norm = interval_.icm_grad_norm / u;
  p.elapsed_s = elapsed_s_;
  return p;
}

void Trainer::train(std::int64_t max_steps, double stop_success,
                    const std::function<void(const TrainProgress&)>& log, bool show) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const double elapsed_before = elapsed_s_;
  stop_.store(false);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_at_convergence_ = stop_success <= 1.0;
    if (stop_at_convergence_ && converged_at_ >= 0) stop_.store(true);
  }
  // Exceptions inside a worker stop everyone and are rethrown here.
  std::vector<std::exception_ptr> errors(workers_.size());
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < workers_.size(); ++w)
    threads.emplace_back([&, w] {
      try {
        workers_[w]->run(max_steps);
      } catch (...) {
        errors[w] = std::current_exception();
        stop_.store(true);
      }
    });

  // The calling thread reports: a snapshot per interval, with steps/s over that interval.
  auto last = start;
  std::int64_t last_steps = steps_.load();
  auto snapshot = [&](bool final) {
    const auto now = Clock::now();
    elapsed_s_ = elapsed_before + std::chrono::duration<double>(now - start).count();
    TrainProgress p = progress();
    const double dt = std::chrono::duration<double>(now - last).count();
    p.steps_per_s = dt > 0 ? static_cast<double>(p.steps - last_steps) / dt : 0.0;
    last = now;
    last_steps = p.steps;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      interval_ = Interval{};
    }
    if (log) log(p);
    if (show)
      std::fprintf(stderr,
                   "\r[a3c] steps %lld  episodes %lld  success %.2f (last %lld)  return %.3f  "
                   "H %.3f  r_int %.4f  %.0f steps/s%s",
                   static_cast<long long>(p.steps), static_cast<long long>(p.episodes),
                   p.running_success, static_cast<long long>(p.window_fill), p.mean_return,
                   p.entropy, p.intrinsic, p.steps_per_s, final ? "\n" : "   ");
    if (stop_success <= 1.0 && p.converged_at >= 0) stop_.store(true);
  };
  const auto period = std::chrono::duration<double>(std::max(0.01, cfg_.log_interval_s));
  auto next = start + std::chrono::duration_cast<Clock::duration>(period);
  while (!stop_.load() && steps_.load(std::memory_order_relaxed) < max_steps) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (stop_success <= 1.0) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (converged_at_ >= 0) stop_.store(true);
    }
    if (Clock::now() >= next) {
      snapshot(false);
      next += std::chrono::duration_cast<Clock::duration>(period);
    }
  }
  for (auto& t : threads) t.join();
  snapshot(true);
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

nlohmann::json Trainer::window_json() const {
  nlohmann::json w = nlohmann::json::array();
  for (const std::uint8_t v : window_) w.push_back(v);
  return w;
}

void Trainer::save(const std::string& path, const nlohmann::json& extra) const {
  nn::Checkpoint ck;
  ck.meta["format"] = "shoal-a3c";
  ck.meta["config"] = to_json(cfg_);
  ck.meta["extra"] = extra;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ck.meta["steps"] = steps_.load();
    ck.meta["episodes"] = episodes_;
    ck.meta["successes"] = successes_;
    ck.meta["updates"] = updates_;
    ck.meta["converged_at"] = converged_at_;
    ck.meta["elapsed_s"] = elapsed_s_;
    ck.meta["window"] = window_json();
  }
  nlohmann::json workers = nlohmann::json::array();
  nn::add_parameters(ck, "params/", model_->layout(), shared_.span());
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    auto& wk = *workers_[w];
    const std::string tag = std::to_string(w);
    workers.push_back({{"adam_steps", wk.adam.steps()},
                       {"act_counter", wk.act_counter},
                       {"generation", wk.generation}});
    nn::add_bytes(ck, "worker" + tag + ".envs", wk.env->save_state());
    nn::add_array(ck, "adam" + tag + ".m", wk.adam.first_moment());
    nn::add_array(ck, "adam" + tag + ".v", wk.adam.second_moment());
    nn::add_array(
        ck, "worker" + tag + ".h",
        std::span<const float>(wk.h_cur.data(), static_cast<std::size_t>(wk.h_cur.size())));
    nn::add_array(
        ck, "worker" + tag + ".c",
        std::span<const float>(wk.c_cur.data(), static_cast<std::size_t>(wk.c_cur.size())));
  }
  ck.meta["workers"] = workers;
  nn::save_checkpoint(path, ck);
}

void Trainer::restore_counters(const nlohmann::json& meta) {
  std::lock_guard<std::mutex> lock(mutex_);
  steps_.store(meta.at("steps").get<std::int64_t>());
  episodes_ = meta.at("episodes").get<std::int64_t>();
  successes_ = meta.at("successes").get<std::int64_t>();
  updates_ = meta.at("updates").get<std::int64_t>();
  converged_at_ = meta.at("converged_at").get<std::int64_t>();
  elapsed_s_ = meta.at("elapsed_s").get<double>();
  window_.clear();
  window_sum_ = 0;
  for (const auto& v : meta.value("window", nlohmann::json::array())) {
    window_.push_back(v.get<std::uint8_t>());
    window_sum_ += window_.back();
  }
}

nlohmann::json Trainer::load(const std::string& path) {
  const nn::Checkpoint ck = nn::load_checkpoint(path);
  if (!ck.meta.contains("format") || ck.meta["format"] != "shoal-a3c")
    throw FileError(path + ": not an A3C checkpoint (meta 'format' is not \"shoal-a3c\")");
  const auto& workers = ck.meta.at("workers");
  if (workers.size() != workers_.size())
    throw FileError(path + ": checkpoint of " + std::to_string(workers.size()) +
                    " workers; this run has " + std::to_string(workers_.size()) +
                    " (set \"workers\" to match)");
  // Everything is read and checked before anything of this trainer changes.
  std::vector<float> params(shared_.size());
  nn::read_parameters(ck, "params/", model_->layout(), params, path);
  const std::size_t hc = static_cast<std::size_t>(workers_[0]->h_cur.size());
  std::vector<std::vector<float>> moments(2 * workers_.size(), std::vector<float>(params.size()));
  std::vector<std::vector<float>> states(2 * workers_.size(), std::vector<float>(hc));
  // A checkpoint written before batches could save their state (the envs were then rebuilt by
  // replaying actions) has none: its envs restart with fresh seeds.
  const bool with_envs = nn::has_bytes(ck, "worker0.envs");
  std::vector<std::vector<std::byte>> envs(workers_.size());
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    const std::string tag = std::to_string(w);
    nn::read_array(ck, "adam" + tag + ".m", moments[2 * w], path);
    nn::read_array(ck, "adam" + tag + ".v", moments[2 * w + 1], path);
    if (with_envs) {
      envs[w] = nn::read_bytes(ck, "worker" + tag + ".envs", path);
      try {
        workers_[w]->env->check_state(envs[w]);
      } catch (const InvalidArgument& e) {
        throw FileError(path + ": worker " + tag + "'s envs do not fit this run (set " +
                        "\"envs_per_worker\" and the env config to match): " + e.what());
      }
      nn::read_array(ck, "worker" + tag + ".h", states[2 * w], path);
      nn::read_array(ck, "worker" + tag + ".c", states[2 * w + 1], path);
    }
  }
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    auto& wk = *workers_[w];
    std::copy(moments[2 * w].begin(), moments[2 * w].end(), wk.adam.first_moment().begin());
    std::copy(moments[2 * w + 1].begin(), moments[2 * w + 1].end(),
              wk.adam.second_moment().begin());
    wk.adam.set_steps(workers[w].at("adam_steps").get<std::int64_t>());
    wk.act_counter = workers[w].at("act_counter").get<std::uint32_t>();
    wk.generation = workers[w].at("generation").get<std::uint64_t>();
    if (with_envs) {
      wk.restore_envs(envs[w]);
      std::copy(states[2 * w].begin(), states[2 * w].end(), wk.h_cur.data());
      std::copy(states[2 * w + 1].begin(), states[2 * w + 1].end(), wk.c_cur.data());
    } else {
      // An older checkpoint without the envs: they restart with fresh seeds.
      ++wk.generation;
      wk.reset_envs();
    }
  }
  std::copy(params.begin(), params.end(), shared_.data());
  nlohmann::json meta = ck.meta;
  if (!with_envs) meta.erase("window");  // the first format kept no window either
  restore_counters(meta);
  return ck.meta.value("extra", nlohmann::json::object());
}

nlohmann::json to_json(const TrainProgress& p) {
  return {{"steps", p.steps},
          {"episodes", p.episodes},
          {"successes", p.successes},
          {"updates", p.updates},
          {"success_rate", p.running_success},
          {"success_window_fill", p.window_fill},
          {"converged_at", p.converged_at},
          {"mean_return", p.mean_return},
          {"policy_loss", p.policy_loss},
          {"value_loss", p.value_loss},
          {"entropy", p.entropy},
          {"inverse_loss", p.inverse_loss},
          {"forward_loss", p.forward_loss},
          {"intrinsic_reward", p.intrinsic},
          {"grad_norm", p.grad_norm},
          {"icm_grad_norm", p.icm_grad_norm},
          {"steps_per_s", p.steps_per_s},
          {"elapsed_s", p.elapsed_s}};
}

}  // namespace shoal::a3c
