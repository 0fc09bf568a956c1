#include "learners/world_model/fixed_gemm.h"

#include <cmath>

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

namespace shoal::wm {
namespace {

// Scalar recipe for one element; the vector paths below perform exactly this per lane.
inline float dot_fixed(const float* w, std::int64_t ldw, std::int64_t i, const float* x,
                       std::int64_t k) {
  float acc = 0.0f;
  for (std::int64_t q = 0; q < k; ++q) acc = std::fma(w[q * ldw + i], x[q], acc);
  return acc;
}

#if defined(__AVX512F__)
constexpr std::int64_t kLanes = 16;
using Vec = __m512;
inline Vec vzero() { return _mm512_setzero_ps(); }
inline Vec vload(const float* p) { return _mm512_loadu_ps(p); }
inline Vec vbroadcast(const float* p) { return _mm512_set1_ps(*p); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
inline void vstore(float* p, Vec v) { _mm512_storeu_ps(p, v); }
#elif defined(__AVX2__) && defined(__FMA__)
constexpr std::int64_t kLanes = 8;
using Vec = __m256;
inline Vec vzero() { return _mm256_setzero_ps(); }
inline Vec vload(const float* p) { return _mm256_loadu_ps(p); }
inline Vec vbroadcast(const float* p) { return _mm256_broadcast_ss(p); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
inline void vstore(float* p, Vec v) { _mm256_storeu_ps(p, v); }
#else
constexpr std::int64_t kLanes = 0;
#endif

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
// A tile of kRows vectors of rows by C columns: C * kRows accumulators stay in registers while
// the k loop streams one column of W per iteration.
template <int C, int kRows>
inline void tile(const float* w, std::int64_t k, std::int64_t ldw, std::int64_t i0, const float* x,
                 std::int64_t ldx, float* out, std::int64_t ldo) {
  Vec acc[C][kRows];
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < kRows; ++r) acc[c][r] = vzero();
  for (std::int64_t q = 0; q < k; ++q) {
    Vec wv[kRows];
    for (int r = 0; r < kRows; ++r) wv[r] = vload(w + q * ldw + i0 + r * kLanes);
    for (int c = 0; c < C; ++c) {
      const Vec xv = vbroadcast(x + c * ldx + q);
      for (int r = 0; r < kRows; ++r) acc[c][r] = vfma(wv[r], xv, acc[c][r]);
    }
  }
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < kRows; ++r) vstore(out + c * ldo + i0 + r * kLanes, acc[c][r]);
}

// All columns against one band of rows: the band of W (rows x k) stays in L1 while the
// columns stream past it.
template <int kRows>
void band(const float* w, std::int64_t k, std::int64_t ldw, std::int64_t i0, const float* x,
          std::int64_t ldx, std::int64_t n, float* out, std::int64_t ldo) {
  std::int64_t j = 0;
  for (; j + 8 <= n; j += 8) tile<8, kRows>(w, k, ldw, i0, x + j * ldx, ldx, out + j * ldo, ldo);
  for (; j + 4 <= n; j += 4) tile<4, kRows>(w, k, ldw, i0, x + j * ldx, ldx, out + j * ldo, ldo);
  for (; j < n; ++j) tile<1, kRows>(w, k, ldw, i0, x + j * ldx, ldx, out + j * ldo, ldo);
}
#endif

}  // namespace

void fixed_gemm(const float* w, std::int64_t m, std::int64_t k, std::int64_t ldw, const float* x,
                std::int64_t ldx, std::int64_t n, float* out, std::int64_t ldo) {
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
  std::int64_t i = 0;
  for (; i + 2 * kLanes <= m; i += 2 * kLanes) band<2>(w, k, ldw, i, x, ldx, n, out, ldo);
  for (; i + kLanes <= m; i += kLanes) band<1>(w, k, ldw, i, x, ldx, n, out, ldo);
  // Rows left over (m not a multiple of the vector width): the same recipe, one at a time.
  for (; i < m; ++i)
    for (std::int64_t j = 0; j < n; ++j) out[j * ldo + i] = dot_fixed(w, ldw, i, x + j * ldx, k);
#else
  for (std::int64_t j = 0; j < n; ++j)
    for (std::int64_t i = 0; i < m; ++i) out[j * ldo + i] = dot_fixed(w, ldw, i, x + j * ldx, k);
#endif
}

}  // namespace shoal::wm
