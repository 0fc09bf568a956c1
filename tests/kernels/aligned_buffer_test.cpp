#include "kernels/aligned_buffer.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace shoal {
namespace {

TEST(AlignedBuffer, IsCacheLineAlignedAndZeroed) {
  for (std::size_t n : {1u, 3u, 17u, 1000u}) {
    AlignedBuffer<float> b(n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % kAlignment, 0u) << n;
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(b[i], 0.0f);
  }
}

TEST(AlignedBuffer, MovesOwnership) {
  AlignedBuffer<int32_t> a(8);
  a[3] = 7;
  const int32_t* p = a.data();
  AlignedBuffer<int32_t> b(std::move(a));
  EXPECT_EQ(b.data(), p);
  EXPECT_EQ(b[3], 7);
  EXPECT_EQ(a.data(), nullptr);
  EXPECT_EQ(a.size(), 0u);
}

}  // namespace
}  // namespace shoal
