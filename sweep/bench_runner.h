#pragma once
// Run kind "bench": the throughput of one batch, as `shoal bench` measures it (bench/throughput.h),
// for sweeps over batch sizes, envs and thread counts (e.g. sweeps/scaling.json).
//
// Parameters (defaults): env "FishMaze-v0", config {}, num_envs 16384, threads 1 (engine threads
// for this run, not the sweep's), adaptive false (true: a step may drop to one thread when that
// is faster), seconds 0.5 per repetition, repetitions 5 (the median is reported), membw_mib 256
// (the buffer of the bandwidth measurement: far larger than the caches).
// Metrics: steps_per_s, membw_gbs (copy bandwidth on the same threads, measured just before),
// bytes_per_step, bw_fraction, several_share, and engine_bytes_per_env (the batch's column
// storage over num_envs; shared tables such as an image pool are included, divided by the batch).
// The kind is not deterministic: every figure but the byte counts depends on the machine and its
// load, and a stored record is reused, never rerun.

#include "sweep/runner.h"

namespace shoal::sweep {

RunnerKind bench_runner();

}  // namespace shoal::sweep
