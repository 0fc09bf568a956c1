#include "learners/a3c/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "batch_envs/registry.h"
#include "kernels/error.h"
#include "kernels/rng.h"
#include "learners/a3c/a3c_loss.h"
#include "learners/nn/checkpoint.h"
#include "learners/nn/optimizers.h"

namespace shoal::a3c {

using nn::Matrix;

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
    reset_envs(0);
  }

  // Starts every env of this worker; `generation` changes the seeds after a resume.
  void reset_envs(std::uint64_t generation) {
    const std::uint64_t seed = (cfg.seed * 1000003ull + generation * 7919ull) * 4096ull +
                               static_cast<std::uint64_t>(index) * envs;
    env->reset(seed);
    encode_rows(env->observation_bytes().data(), 0);
    h_cur.setZero();
    c_cur.setZero();
  }

  void encode_rows(const std::byte* rows, std::int64_t first_col) {
    const std::size_t row = model->obs_row_bytes();
    for (std::int64_t b = 0; b < envs; ++b)
      model->encode(rows + b * row, obs.col(first_col + b).data());
  }

  // One rollout and one shared update. The rollout has `steps` steps, or fewer when
  // cut_at_episode_end ends it at an episode end (one env per worker, as the reference's runner).
  void update() {
    nn::load_shared(trainer.shared_.data(), local.span());
    const float* p = local.data();
    PolicyNet& policy = model->policy();
    const std::int64_t a_count = model->num_actions();
    const std::size_t row = model->obs_row_bytes();
    final_rows.clear();
    double ep_returns = 0;
    std::int64_t ep_count = 0;
    std::int64_t T = steps;

    // Act: batched inference over the sub-batch, one env step per rollout step.
    for (std::int64_t t = 0; t < steps; ++t) {
      policy.forward(p, obs.middleCols(t * envs, envs), caches[t], &h_cur, &c_cur);
      if (policy.recurrent()) {
        h_cur = caches[t].lstm.h;
        c_cur = caches[t].lstm.c;
      }
      CounterRng rng(cfg.seed, static_cast<std::uint32_t>(index), act_counter++, RngStream::Policy);
      for (std::int64_t b = 0; b < envs; ++b) {
        const float u = rng.uniform_float();
        float acc = 0;
        std::int32_t a = static_cast<std::int32_t>(a_count - 1);
        for (std::int64_t j = 0; j < a_count; ++j) {
          acc += std::exp(caches[t].log_probs(j, b));
          if (u < acc) {
            a = static_cast<std::int32_t>(j);
            break;
          }
        }
        actions[t * envs + b] = a;
      }
      env->step(std::span<const std::int32_t>(actions.data() + t * envs, envs));
      const auto r = env->reward();
      const auto term = env->terminated();
      const auto trunc = env->truncated();
      encode_rows(env->observation_bytes().data(), (t + 1) * envs);
      const std::byte* fin = env->final_observation_bytes().data();
      bool ended = false;
      for (std::int64_t b = 0; b < envs; ++b) {
        const std::size_t i = static_cast<std::size_t>(t * envs + b);
        const float clip = static_cast<float>(cfg.reward_clip);
        rewards[i] = std::clamp(r[b], -clip, clip);
        // A time limit also ends the sum (as the reference does); the next obs is a reset one.
        dones[i] = term[b] | trunc[b];
        first[i] = static_cast<std::int64_t>(i);
        second[i] = static_cast<std::int64_t>(i) + envs;
        if (dones[i]) {
          ended = true;
          // A new episode starts from a zero LSTM state.
          h_cur.col(b).setZero();
          c_cur.col(b).setZero();
          trainer.record_episode(term[b] && r[b] > 0);
          ep_returns += env->episode_return()[b];
          ++ep_count;
          // The ICM's next state of a terminal step is the terminal observation, kept aside.
          // Stored after the rollout's own columns; the matrix grows (keeping its contents)
          // in whole sub-batches when a rollout has more episode ends than ever before.
          const auto col = (steps + 1) * envs + static_cast<std::int64_t>(final_rows.size());
          final_rows.push_back(static_cast<std::int64_t>(i));
          if (col >= obs.cols()) obs.conservativeResize(obs.rows(), obs.cols() + envs);
          model->encode(fin + b * row, obs.col(col).data());
        }
      }
      if (ended && cfg.cut_at_episode_end) {
        T = t + 1;
        break;
      }
    }
    const auto finals = static_cast<std::int64_t>(final_rows.size());
    const std::int64_t n = T * envs;  // samples of this rollout
    // A cut rollout's terminal observations move up to follow its own columns.
    const std::int64_t base = (T + 1) * envs;
    if (T < steps)
      for (std::int64_t k = 0; k < finals; ++k) obs.col(base + k) = obs.col((steps + 1) * envs + k);

    // Bootstrap values of the observation after the rollout.
    policy.forward(p, obs.middleCols(T * envs, envs), boot_cache, &h_cur, &c_cur);
    for (std::int64_t b = 0; b < envs; ++b) bootstrap[b] = boot_cache.value(0, b);

    grads.fill(0.0f);
    double intrinsic_mean = 0, inv_loss = 0, fwd_loss = 0;
    const auto un = static_cast<std::size_t>(n);
    if (IcmNet* icm = model->icm()) {
      // All observations of the rollout plus the terminal ones through the ICM at once. The
      // terminal block is padded to whole sub-batches, at least one: the ICM's activations then
      // keep one size (a rollout rarely ends more than `envs` episodes), since reallocating them
      // (tens of MB for the conv encoder) costs page faults on every update.
      const std::int64_t pad = std::max<std::int64_t>(envs, (finals + envs - 1) / envs * envs);
      for (std::int64_t k = 0; k < finals; ++k) second[final_rows[k]] = base + k;
      // Unused padding columns hold stale data; they are encoded but no transition uses them.
      const IcmOutput out =
          icm->run(p, obs.leftCols(base + pad), std::span<const std::int64_t>(first.data(), un),
                   std::span<const std::int64_t>(second.data(), un),
                   std::span<const std::int32_t>(actions.data(), un), grads.data());
      for (std::size_t i = 0; i < un; ++i) {
        rewards[i] += out.intrinsic[i];
        intrinsic_mean += out.intrinsic[i];
      }
      intrinsic_mean /= static_cast<double>(n);
      inv_loss = out.inverse_loss;
      fwd_loss = out.forward_loss;
    }

    // Returns, then the policy's backward pass step by step over the cached activations.
    n_step_returns(std::span<const float>(rewards.data(), un),
                   std::span<const std::uint8_t>(dones.data(), un), bootstrap, T, envs,
                   static_cast<float>(cfg.gamma), std::span<float>(returns.data(), un));
    // Reverse order, so the LSTM core's gradient flows back through time; it is cut where an
    // episode ended (the next step started from a zero state) and at the rollout's start.
    A3cLossParts parts;
    dh_carry.setZero(h_cur.rows(), envs);
    dc_carry.setZero(c_cur.rows(), envs);
    for (std::int64_t t = T; t-- > 0;) {
      const std::size_t o = static_cast<std::size_t>(t * envs);
      a3c_step_loss(caches[t].log_probs, caches[t].value,
                    std::span<const std::int32_t>(actions.data() + o, envs),
                    std::span<const float>(returns.data() + o, envs), n,
                    static_cast<float>(cfg.value_coef), static_cast<float>(cfg.entropy_coef), parts,
                    dlogits, dvalue, dlogp);
      policy.backward(p, obs.middleCols(t * envs, envs), caches[t], dlogits, dvalue, grads.data(),
                      &dh_carry, &dc_carry);
      if (policy.recurrent() && t > 0)
        for (std::int64_t b = 0; b < envs; ++b)
          if (dones[o - envs + b]) {
            dh_carry.col(b).setZero();
            dc_carry.col(b).setZero();
          }
    }
    // Both losses are means over the rollout; the reference scales them by 20 and clips the
    // policy and ICM gradients each on its own.
    const GradNorms norms = scale_and_clip(
        grads.span(), static_cast<std::size_t>(model->policy_size()),
        static_cast<float>(cfg.loss_scale), static_cast<float>(cfg.grad_clip), cfg.clip);
    adam.step_shared(trainer.shared_.data(), grads.span());

    // The last observation starts the next rollout.
    obs.leftCols(envs) = obs.middleCols(T * envs, envs);
    trainer.steps_.fetch_add(n, std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(trainer.mutex_);
      auto& in = trainer.interval_;
      in.returns += ep_returns;
      in.episodes += static_cast<double>(ep_count);
      in.policy += parts.policy;
      in.value += parts.value;
      in.entropy += parts.entropy;
      in.inverse += inv_loss;
      in.forward += fwd_loss;
      in.intrinsic += intrinsic_mean;
      in.grad_norm += norms.policy;
      in.icm_grad_norm += norms.icm;
      in.updates += 1;
      ++trainer.updates_;
    }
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
  std::vector<std::int32_t> actions;
  std::vector<float> rewards, returns, bootstrap;
  std::vector<std::uint8_t> dones;
  std::vector<std::int64_t> first, second, final_rows;
  Matrix obs, dlogits, dvalue, dlogp, h_cur, c_cur, dh_carry, dc_carry;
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
      static_cast<double>(window_sum_) >= threshold_ * cfg_.success_window)
    converged_at_ = steps_.load(std::memory_order_relaxed);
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

void Trainer::save(const std::string& path) const {
  nn::Checkpoint ck;
  ck.meta["format"] = "shoal-a3c";
  ck.meta["config"] = to_json(cfg_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ck.meta["steps"] = steps_.load();
    ck.meta["episodes"] = episodes_;
    ck.meta["successes"] = successes_;
    ck.meta["updates"] = updates_;
    ck.meta["converged_at"] = converged_at_;
    ck.meta["elapsed_s"] = elapsed_s_;
  }
  nlohmann::json workers = nlohmann::json::array();
  nn::add_parameters(ck, "params/", model_->layout(), shared_.span());
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    auto& wk = *workers_[w];
    workers.push_back({{"adam_steps", wk.adam.steps()},
                       {"act_counter", wk.act_counter},
                       {"generation", wk.generation}});
    nn::add_array(ck, "adam" + std::to_string(w) + ".m", wk.adam.first_moment());
    nn::add_array(ck, "adam" + std::to_string(w) + ".v", wk.adam.second_moment());
  }
  ck.meta["workers"] = workers;
  nn::save_checkpoint(path, ck);
}

void Trainer::load(const std::string& path) {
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
  std::vector<std::vector<float>> moments(2 * workers_.size(), std::vector<float>(params.size()));
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    nn::read_array(ck, "adam" + std::to_string(w) + ".m", moments[2 * w], path);
    nn::read_array(ck, "adam" + std::to_string(w) + ".v", moments[2 * w + 1], path);
  }
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    auto& wk = *workers_[w];
    std::copy(moments[2 * w].begin(), moments[2 * w].end(), wk.adam.first_moment().begin());
    std::copy(moments[2 * w + 1].begin(), moments[2 * w + 1].end(),
              wk.adam.second_moment().begin());
    wk.adam.set_steps(workers[w].at("adam_steps").get<std::int64_t>());
    wk.act_counter = workers[w].at("act_counter").get<std::uint32_t>();
    // The envs are not in the checkpoint: they restart with fresh seeds.
    wk.generation = workers[w].at("generation").get<std::uint64_t>() + 1;
    wk.reset_envs(wk.generation);
  }
  std::copy(params.begin(), params.end(), shared_.data());
  std::lock_guard<std::mutex> lock(mutex_);
  steps_.store(ck.meta.at("steps").get<std::int64_t>());
  episodes_ = ck.meta.at("episodes").get<std::int64_t>();
  successes_ = ck.meta.at("successes").get<std::int64_t>();
  updates_ = ck.meta.at("updates").get<std::int64_t>();
  converged_at_ = ck.meta.at("converged_at").get<std::int64_t>();
  elapsed_s_ = ck.meta.at("elapsed_s").get<double>();
  window_.clear();
  window_sum_ = 0;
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
