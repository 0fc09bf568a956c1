#include "core/aligned_buffer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>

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
TEST(AlignedBuffer, CountAlignedBytesNestsAndRestoresOnThrow) {
  std::size_t outer = 0, inner = 0;
  {
    const CountAlignedBytes count_outer(outer);
    AlignedBuffer<float> a(16);  // one cache line
    {
      const CountAlignedBytes count_inner(inner);
      AlignedBuffer<uint8_t> b(65);  // two
    }
    AlignedBuffer<uint8_t> c(1);  // the outer counter again
    try {
      const CountAlignedBytes count_inner(inner);
      throw std::runtime_error("leaves the scope");
    } catch (const std::runtime_error&) {
    }
    AlignedBuffer<uint8_t> d(1);
  }
  EXPECT_EQ(outer, 3 * kAlignment);
  EXPECT_EQ(inner, 2 * kAlignment);
  EXPECT_EQ(aligned_bytes_counter, nullptr);
}

}  // namespace shoal
