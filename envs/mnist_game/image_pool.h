#pragma once
// What the MNIST game is played with, for anyone who generates or reads its games (the world
// model's experience, its data split, contact sheets): the image sizes, the observation kinds and
// the shared image pool a batch draws its images from.

#include <array>
#include <cstdint>
#include <string>

#include "core/aligned_buffer.h"

namespace shoal {

inline constexpr int32_t kMnistDigits = 10;
inline constexpr int32_t kMnistSide = 28;
inline constexpr int32_t kMnistImageBytes = kMnistSide * kMnistSide;

// What the env shows: the image (uint8 28x28), the image's id in the pool (int32), or the true
// digit (int32, for evaluation).
enum class MnistObs : uint8_t { Pixels, Index, Digit };

// A loaded data set, as the kernel reads it. Immutable once built.
struct MnistImagePool {
  int32_t count = 0;
  AlignedBuffer<uint8_t> pixels;                        // (count x 28 x 28)
  AlignedBuffer<uint8_t> labels;                        // (count) digit of each image
  AlignedBuffer<int32_t> ids_by_digit;                  // (count) image ids, ordered by label
  std::array<int32_t, kMnistDigits + 1> digit_begin{};  // ids of digit d: [begin[d], begin[d+1])
  std::string source;                                   // the images file, for messages
};

}  // namespace shoal
