#include "learners/a3c/stride_stack.h"

#include <cstring>
#include <string>

#include "core/error.h"

namespace shoal::a3c {

StrideStack::StrideStack(std::int64_t envs, std::int64_t frames, std::int64_t frame_bytes,
                         std::int64_t stride)
    : frames_(frames), frame_bytes_(frame_bytes), stride_(stride) {
  if (envs < 0 || frames < 1 || frame_bytes < 1 || stride < 1)
    throw InvalidArgument("StrideStack: envs " + std::to_string(envs) + ", frames " +
                          std::to_string(frames) + ", frame bytes " + std::to_string(frame_bytes) +
                          ", stride " + std::to_string(stride) +
                          "; expected envs >= 0 and the others >= 1");
  // The oldest frame shown is (frames - 1) * stride steps back.
  ring_ = (frames - 1) * stride + 1;
  data_.resize(static_cast<std::size_t>(envs * ring_ * frame_bytes));
  newest_.assign(static_cast<std::size_t>(envs), 0);
}

const std::uint8_t* StrideStack::slot(std::int64_t b, std::int64_t age) const {
  const std::int64_t k = ((newest_[b] - age) % ring_ + ring_) % ring_;
  return data_.data() + (b * ring_ + k) * frame_bytes_;
}

void StrideStack::start(std::int64_t b, const std::uint8_t* obs) {
  const std::uint8_t* frame = obs + (frames_ - 1) * frame_bytes_;
  std::uint8_t* ring = data_.data() + b * ring_ * frame_bytes_;
  for (std::int64_t k = 0; k < ring_; ++k)
    std::memcpy(ring + k * frame_bytes_, frame, frame_bytes_);
  newest_[b] = 0;
}

void StrideStack::push(std::int64_t b, const std::uint8_t* obs) {
  newest_[b] = (newest_[b] + 1) % ring_;
  std::memcpy(data_.data() + (b * ring_ + newest_[b]) * frame_bytes_,
              obs + (frames_ - 1) * frame_bytes_, frame_bytes_);
}

void StrideStack::write(std::int64_t b, std::uint8_t* out) const {
  for (std::int64_t j = 0; j < frames_; ++j)
    std::memcpy(out + j * frame_bytes_, slot(b, (frames_ - 1 - j) * stride_), frame_bytes_);
}

}  // namespace shoal::a3c
