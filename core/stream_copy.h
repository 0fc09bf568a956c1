#pragma once
// Writing large batch arrays that nobody reads back soon (observation rows): non-temporal
// copies, their fence, and page prefetches for write. Used by the Monster Kong pixel step and
// measured on their own by bench/micro_kernels.cpp.

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace shoal {

// Copies n bytes to dst with non-temporal stores where dst and n are 16-byte multiples (the
// observation rows of a 42 x 42 x 4 stack are), else with memcpy: 16-byte stores up to a cache
// line boundary, then whole lines, then the rest. Call stream_fence before other threads
// read dst.
inline void stream_copy(uint8_t* dst, const uint8_t* src, std::size_t n) {
#if defined(__SSE2__)
  if ((reinterpret_cast<std::uintptr_t>(dst) % 16) == 0 && n % 16 == 0) {
    const auto stream16 = [&](std::size_t k) {
      _mm_stream_si128(reinterpret_cast<__m128i*>(dst + k),
                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + k)));
    };
    std::size_t k = 0;
    for (; k < n && (reinterpret_cast<std::uintptr_t>(dst + k) % 64) != 0; k += 16) stream16(k);
    for (; k + 64 <= n; k += 64) {
#if defined(__AVX512F__)
      _mm512_stream_si512(reinterpret_cast<__m512i*>(dst + k),
                          _mm512_loadu_si512(reinterpret_cast<const void*>(src + k)));
#elif defined(__AVX__)
      _mm256_stream_si256(reinterpret_cast<__m256i*>(dst + k),
                          _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + k)));
      _mm256_stream_si256(reinterpret_cast<__m256i*>(dst + k + 32),
                          _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + k + 32)));
#else
      for (std::size_t q = 0; q < 64; q += 16) stream16(k + q);
#endif
    }
    for (; k < n; k += 16) stream16(k);
    return;
  }
#endif
  std::memcpy(dst, src, n);
}

// Asks for write ownership of one line in each 4 KiB page that begins in [at, at + n), without
// waiting for it. On this project's VMs a store stream over far more pages than the TLB holds
// wrote 30 GB/s on one core without this and 45 with it done two rows ahead; the likely reason
// is that a streaming store waits for its page's translation, which the prefetch starts early
// (docs/monster_kong.md, "the pages two rows on are prefetched": Monster Kong's pixel stacks). An
// address, not a pointer: the range may lie past the buffer's end, which a prefetch (it never
// faults) may touch but a pointer may not point to.
inline void prefetch_pages(std::uintptr_t at, std::size_t n) {
  for (std::uintptr_t page = (at + 4095) & ~std::uintptr_t{4095}; page < at + n; page += 4096)
    __builtin_prefetch(reinterpret_cast<const void*>(page), 1, 3);
}

inline void stream_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

}  // namespace shoal
