#pragma once
// A frame stack with a stride, built by the evaluation from the newest frame of each observation:
// with stride k the stack at agent step t holds the frames of steps t - (S-1)k, ..., t - k, t
// (S frames, oldest first), where an env's own stack holds those of t - S + 1, ..., t. Steps
// before the episode's first count as the first, as the env's reset stack repeats its first
// frame. The env draws every frame of its stack as the newest frame of its step was drawn
// (tests/learners/a3c/stride_stack_test.cpp checks it), so stride 1 gives the env's own stack.
//
// Why: a policy trained at action repeat 4 sees frames 4 game frames apart; at repeat 1 its own
// stack spans a quarter of that motion. At repeat 1 with stride 4 it acts every frame but sees
// what it was trained on, which separates the two changes that repeat 1 makes.

#include <cstdint>
#include <vector>

namespace shoal::a3c {

class StrideStack {
 public:
  // `envs` stacks of `frames` frames of `frame_bytes` bytes each, `stride` steps apart (>= 1).
  StrideStack(std::int64_t envs, std::int64_t frames, std::int64_t frame_bytes,
              std::int64_t stride);

  // Env b's episode starts: every slot holds the newest frame of obs (frames x frame_bytes).
  void start(std::int64_t b, const std::uint8_t* obs);
  // Env b took a step; obs is its new observation.
  void push(std::int64_t b, const std::uint8_t* obs);
  // Env b's strided stack (frames x frame_bytes, oldest first) into out.
  void write(std::int64_t b, std::uint8_t* out) const;

 private:
  const std::uint8_t* slot(std::int64_t b, std::int64_t age) const;

  std::int64_t frames_, frame_bytes_, stride_, ring_;
  std::vector<std::uint8_t> data_;    // (envs x ring x frame_bytes) the newest frames
  std::vector<std::int64_t> newest_;  // (envs) ring index of the newest frame
};

}  // namespace shoal::a3c
