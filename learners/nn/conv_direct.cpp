#include "learners/nn/conv_direct.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "core/error.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace shoal::nn {
namespace {

// Register types as traits, so that every kernel below is written once: V::kLanes floats per
// vector. Avx512 (16 lanes, 32 registers) serves channel counts that are multiples of 16 where
// the CPU has it; Lanes8 (AVX2, or a plain array with the same per-lane fma elsewhere) the
// others. Both perform the same fma per lane in the same order, so the results are the same bits.
#if defined(__AVX512F__)
struct Avx512 {
  static constexpr std::int64_t kLanes = 16;
  static constexpr int kPixels = 6;  // output pixels per register block
  static constexpr int kTaps = 6;    // weight-gradient taps per register block
  static constexpr int kRegs = 32;   // vector registers
  static constexpr int kAcc = 16;    // at most this many accumulators per block
  using T = __m512;
  static T zero() { return _mm512_setzero_ps(); }
  static T load(const float* p) { return _mm512_loadu_ps(p); }
  static T broadcast(const float* p) { return _mm512_set1_ps(*p); }
  // Keeps v in a register: without it GCC folds the load into each fma that uses v, and the
  // loop becomes bound by loads instead of fmas.
  static void hold(T& v) { asm("" : "+v"(v)); }
  static T fma(T a, T b, T c) { return _mm512_fmadd_ps(a, b, c); }
  static T add(T a, T b) { return _mm512_add_ps(a, b); }
  static void store(float* p, T v) { _mm512_storeu_ps(p, v); }
};
#endif
#if defined(__AVX2__) && defined(__FMA__)
struct Lanes8 {
  static constexpr std::int64_t kLanes = 8;
  static constexpr int kPixels = 2;
  static constexpr int kTaps = 3;
  static constexpr int kRegs = 16;
  static constexpr int kAcc = 8;
  using T = __m256;
  static T zero() { return _mm256_setzero_ps(); }
  static T load(const float* p) { return _mm256_loadu_ps(p); }
  static T broadcast(const float* p) { return _mm256_broadcast_ss(p); }
  static void hold(T& v) { asm("" : "+x"(v)); }
  static T fma(T a, T b, T c) { return _mm256_fmadd_ps(a, b, c); }
  static T add(T a, T b) { return _mm256_add_ps(a, b); }
  static void store(float* p, T v) { _mm256_storeu_ps(p, v); }
};
#else
struct Lanes8 {
  static constexpr std::int64_t kLanes = 8;
  static constexpr int kPixels = 2;
  static constexpr int kTaps = 3;
  static constexpr int kRegs = 16;
  static constexpr int kAcc = 8;
  struct T {
    float f[kLanes];
  };
  static T zero() { return T{}; }
  static T load(const float* p) {
    T v;
    std::memcpy(v.f, p, sizeof v.f);
    return v;
  }
  static void hold(T&) {}
  static T broadcast(const float* p) {
    T v;
    std::fill(v.f, v.f + kLanes, *p);
    return v;
  }
  static T fma(T a, T b, T c) {
    for (std::int64_t i = 0; i < kLanes; ++i) c.f[i] = std::fma(a.f[i], b.f[i], c.f[i]);
    return c;
  }
  static T add(T a, T b) {
    for (std::int64_t i = 0; i < kLanes; ++i) a.f[i] += b.f[i];
    return a;
  }
  static void store(float* p, T v) { std::memcpy(p, v.f, sizeof v.f); }
};
#endif
constexpr std::int64_t kLanes = Lanes8::kLanes;  // the channel granularity of the kernels

// The layer's sizes, with the padded image: every tap of every output pixel falls inside its
// hp x wp pixels; pixel (iy, ix) of the input is pixel (iy + pt, ix + pl) of the padded image.
struct Geometry {
  std::int64_t k, s, h, w, c, oh, ow, co, hp, wp, pt, pl;
  std::int64_t row() const { return wp * c; }  // floats per padded row
  std::int64_t padded_size() const { return hp * row(); }
};

Geometry geometry_of(const Conv2d& conv) {
  const ImageShape in = conv.in_shape(), out = conv.out_shape();
  const std::int64_t k = conv.kernel(), s = conv.stride();
  return {k,
          s,
          in.height,
          in.width,
          in.channels,
          out.height,
          out.width,
          out.channels,
          (out.height - 1) * s + k,
          (out.width - 1) * s + k,
          conv.pad_top(),
          conv.pad_left()};
}

// Writes every float of the padded image: the input's pixels inside, zeros around them.
void pad_image(const Geometry& g, const float* image, float* padded) {
  const std::int64_t ix0 = std::max<std::int64_t>(0, -g.pl);
  const std::int64_t ix1 = std::min(g.w, g.wp - g.pl);
  for (std::int64_t py = 0; py < g.hp; ++py) {
    float* row = padded + py * g.row();
    const std::int64_t iy = py - g.pt;
    if (iy < 0 || iy >= g.h || ix1 <= ix0) {
      std::fill(row, row + g.row(), 0.0f);
      continue;
    }
    const std::int64_t first = (ix0 + g.pl) * g.c, last = (ix1 + g.pl) * g.c;
    std::fill(row, row + first, 0.0f);
    std::memcpy(row + first, image + (iy * g.w + ix0) * g.c,
                sizeof(float) * static_cast<std::size_t>(last - first));
    std::fill(row + last, row + g.row(), 0.0f);
  }
}

// Copies the input's pixels out of a padded gradient image.
void crop_image(const Geometry& g, const float* padded, float* image) {
  for (std::int64_t iy = 0; iy < g.h; ++iy) {
    const std::int64_t py = iy + g.pt;
    for (std::int64_t ix = 0; ix < g.w; ++ix) {
      const std::int64_t px = ix + g.pl;
      float* dst = image + (iy * g.w + ix) * g.c;
      // A pixel outside the padded image is read by no tap: its gradient is zero.
      if (py < 0 || py >= g.hp || px < 0 || px >= g.wp) {
        std::fill(dst, dst + g.c, 0.0f);
        continue;
      }
      std::memcpy(dst, padded + py * g.row() + px * g.c, sizeof(float) * g.c);
    }
  }
}

// Runs block<Q>(first) over n items split into ceil(n / P) blocks as even as possible (Q is
// n / blocks or one more, at most P): 21 pixels in blocks of at most 6 go as 6 5 5 5.
// A block of one pixel would leave the accumulators' fma chains latency-bound.
template <int Q, typename F>
inline void block_of(std::int64_t q, std::int64_t first, F& block) {
  if constexpr (Q > 1) {
    if (q < Q) return block_of<Q - 1>(q, first, block);
  }
  block.template operator()<Q>(first);
}

template <int P, typename F>
inline void in_blocks(std::int64_t n, F&& block) {
  const std::int64_t blocks = (n + P - 1) / P;
  if (blocks == 0) return;
  const std::int64_t base = n / blocks, longer = n % blocks;
  std::int64_t i = 0;
  for (std::int64_t b = 0; b < blocks; ++b) {
    const std::int64_t q = base + (b < longer ? 1 : 0);
    block_of<P>(q, i, block);
    i += q;
  }
}

// P output pixels, consecutive in row-major order (a block may go on into the next row, so that
// a 7 x 7 image runs as 6 and 5 pixel blocks rather than 4 and 3 per row): src[p] is pixel p's
// top-left tap in the padded image, dst the first pixel's outputs (the others follow it).
template <class V, int NV, int P>
inline void forward_pixels(const Geometry& g, const float* w, const float* bias,
                           const float* const* src, float* dst) {
  constexpr std::int64_t kCo = NV * V::kLanes;
  typename V::T acc[P][NV];
  for (int p = 0; p < P; ++p)
    for (int v = 0; v < NV; ++v) acc[p][v] = V::load(bias + v * V::kLanes);
  // One kernel row's taps (kx, c) are k * c consecutive floats of the padded row and k * c
  // consecutive weight columns.
  const std::int64_t run = g.k * g.c, row = g.row(), k = g.k;
  const float* xs[P];
  for (int p = 0; p < P; ++p) xs[p] = src[p];
  const float* wr = w;
  for (std::int64_t ky = 0; ky < k; ++ky) {
    for (std::int64_t q = 0; q < run; ++q) {
      typename V::T wv[NV];
      for (int v = 0; v < NV; ++v) V::hold(wv[v] = V::load(wr + q * kCo + v * V::kLanes));
      for (int p = 0; p < P; ++p) {
        const typename V::T xv = V::broadcast(xs[p] + q);
        for (int v = 0; v < NV; ++v) acc[p][v] = V::fma(wv[v], xv, acc[p][v]);
      }
    }
    wr += run * kCo;
    for (int p = 0; p < P; ++p) xs[p] += row;
  }
  for (int p = 0; p < P; ++p)
    for (int v = 0; v < NV; ++v) V::store(dst + p * kCo + v * V::kLanes, acc[p][v]);
}

template <class V, int NV>
void forward_image(const Geometry& g, const float* w, const float* bias, const float* padded,
                   float* out) {
  const std::int64_t ow = g.ow, pixel_step = g.s * g.c, row_step = g.s * g.row();
  in_blocks<V::kPixels>(g.oh * ow, [&]<int P>(std::int64_t first) {
    const float* src[P];
    for (int p = 0; p < P; ++p) {
      const std::int64_t i = first + p, oy = i / ow, ox = i - oy * ow;
      src[p] = padded + oy * row_step + ox * pixel_step;
    }
    forward_pixels<V, NV, P>(g, w, bias, src, out + first * NV * V::kLanes);
  });
}

// The weight gradient of R consecutive taps (in (ky, kx, c) order, a block may span kernel
// rows) over one sample's pixels, added into their gradient columns gw (consecutive too). off[r]
// is tap r's float offset from a pixel's top-left tap in the padded image.
template <class V, int NV, int R>
inline void weight_grad_taps(const Geometry& g, const float* dy, const float* padded,
                             const std::int64_t* off, float* gw) {
  constexpr std::int64_t kCo = NV * V::kLanes;
  typename V::T acc[R][NV];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) acc[r][v] = V::zero();
  // The offsets in registers: each pixel's taps are then one base register plus an index.
  std::int64_t o[R];
  for (int r = 0; r < R; ++r) o[r] = off[r];
  const std::int64_t oh = g.oh, ow = g.ow, pixel_step = g.s * g.c, row_step = g.s * g.row();
  const float* d = dy;
  for (std::int64_t oy = 0; oy < oh; ++oy) {
    const float* xp = padded + oy * row_step;
    for (std::int64_t ox = 0; ox < ow; ++ox, xp += pixel_step, d += kCo) {
      typename V::T xv[R];
      for (int r = 0; r < R; ++r) xv[r] = V::broadcast(xp + o[r]);
      for (int v = 0; v < NV; ++v) {
        const typename V::T dv = V::load(d + v * V::kLanes);
        for (int r = 0; r < R; ++r) acc[r][v] = V::fma(dv, xv[r], acc[r][v]);
      }
    }
  }
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) {
      float* out = gw + r * kCo + v * V::kLanes;
      V::store(out, V::add(V::load(out), acc[r][v]));
    }
}

// tap_off holds the k * k * c taps' offsets (ky * row + kx * c + ci) in (ky, kx, c) order.
template <class V, int NV>
void weight_grad_image(const Geometry& g, const float* dy, const float* padded,
                       const std::int64_t* tap_off, float* gw, float* gb) {
  constexpr std::int64_t kCo = NV * V::kLanes;
  // Every tap's sum is its own, so blocks may take taps of several kernel rows: conv1 of the
  // world model (one input channel) then runs 25 taps as 5 blocks of 5 instead of 25 of 1.
  in_blocks<V::kTaps>(g.k * g.k * g.c, [&]<int R>(std::int64_t first) {
    weight_grad_taps<V, NV, R>(g, dy, padded, tap_off + first, gw + first * kCo);
  });
  typename V::T acc[NV];
  for (int v = 0; v < NV; ++v) acc[v] = V::zero();
  for (std::int64_t p = 0; p < g.oh * g.ow; ++p)
    for (int v = 0; v < NV; ++v) acc[v] = V::add(acc[v], V::load(dy + p * kCo + v * V::kLanes));
  for (int v = 0; v < NV; ++v)
    V::store(gb + v * V::kLanes, V::add(V::load(gb + v * V::kLanes), acc[v]));
}

// The taps' offsets from a pixel's top-left tap in the padded image, in (ky, kx, c) order; with
// per_channel false one per (ky, kx), to its first channel.
std::vector<std::int64_t> tap_offsets(const Geometry& g, bool per_channel) {
  std::vector<std::int64_t> off;
  const std::int64_t n = per_channel ? g.c : 1;
  off.reserve(static_cast<std::size_t>(g.k * g.k * n));
  for (std::int64_t ky = 0; ky < g.k; ++ky)
    for (std::int64_t kx = 0; kx < g.k; ++kx)
      for (std::int64_t ci = 0; ci < n; ++ci) off.push_back(ky * g.row() + kx * g.c + ci);
  return off;
}

// The weight as k*k taps of (out_channels x in_channels), in_channels fastest.
void transpose_taps(const Geometry& g, const float* w, float* wt) {
  for (std::int64_t tap = 0; tap < g.k * g.k; ++tap)
    for (std::int64_t ci = 0; ci < g.c; ++ci)
      for (std::int64_t o = 0; o < g.co; ++o)
        wt[(tap * g.co + o) * g.c + ci] = w[(tap * g.c + ci) * g.co + o];
}

// How many taps the input gradient computes at once for a block of P pixels with NI vectors of
// input channels: as many as keep at most kAcc accumulators and, with the taps' weight vectors
// and a broadcast, fit the registers (at most 4). A short block (the 3 of a 7 pixel row) then
// still runs enough independent fma chains.
template <class V, int NI, int P>
constexpr int input_grad_taps() {
  int t = 1;
  while (t < 4 && (t + 1) * P * NI <= V::kAcc && (t + 1) * NI * (P + 1) + 1 <= V::kRegs - 3) ++t;
  return t;
}

// The input gradient of T consecutive taps (wt the first one's transposed weight, off their
// offsets) for P output pixels of one row, one stride apart: d is the first pixel's output
// gradient, dst the padded gradient image at its top-left tap. The sums go into dst tap after
// tap, each tap's pixels left to right, as one tap at a time would add them.
template <class V, int NI, int P, int T>
[[gnu::noinline]] void input_grad_taps(std::int64_t co, std::int64_t pixel_step, const float* wt,
                                       const std::int64_t* off, const float* d, float* dst) {
  constexpr std::int64_t kC = NI * V::kLanes;
  typename V::T acc[T][P][NI];
  for (int t = 0; t < T; ++t)
    for (int p = 0; p < P; ++p)
      for (int v = 0; v < NI; ++v) acc[t][p][v] = V::zero();
  const std::int64_t tap_size = co * kC;
  for (std::int64_t o = 0; o < co; ++o, wt += kC) {
    typename V::T wv[T][NI];
    for (int t = 0; t < T; ++t)
      for (int v = 0; v < NI; ++v) V::hold(wv[t][v] = V::load(wt + t * tap_size + v * V::kLanes));
    for (int p = 0; p < P; ++p) {
      const typename V::T dv = V::broadcast(d + p * co + o);
      for (int t = 0; t < T; ++t)
        for (int v = 0; v < NI; ++v) acc[t][p][v] = V::fma(wv[t][v], dv, acc[t][p][v]);
    }
  }
  for (int t = 0; t < T; ++t)
    for (int p = 0; p < P; ++p) {
      float* out = dst + off[t] + p * pixel_step;
      for (int v = 0; v < NI; ++v)
        V::store(out + v * V::kLanes, V::add(V::load(out + v * V::kLanes), acc[t][p][v]));
    }
}

// All k * k taps of a block of P pixels, T at a time and the rest one by one, in (ky, kx) order.
template <class V, int NI, int P>
inline void input_grad_pixels(const Geometry& g, const float* wt, const std::int64_t* off,
                              const float* d, float* dst) {
  constexpr int T = input_grad_taps<V, NI, P>();
  const std::int64_t taps = g.k * g.k, co = g.co, pixel_step = g.s * g.c;
  const std::int64_t tap_size = co * NI * V::kLanes;
  std::int64_t t = 0;
  for (; t + T <= taps; t += T)
    input_grad_taps<V, NI, P, T>(co, pixel_step, wt + t * tap_size, off + t, d, dst);
  for (; t < taps; ++t)
    input_grad_taps<V, NI, P, 1>(co, pixel_step, wt + t * tap_size, off + t, d, dst);
}

// The input gradient's order, which its bits depend on: output rows top to bottom, each row's
// pixels in blocks of V::kPixels (split as in_blocks does), a block's taps in (ky, kx) order.
// tap_off holds one offset per (ky, kx) (tap_offsets with per_channel false).
template <class V, int NI>
void input_grad_image(const Geometry& g, const float* wt, const std::int64_t* tap_off,
                      const float* dy, float* dpadded) {
  std::fill(dpadded, dpadded + g.padded_size(), 0.0f);
  for (std::int64_t oy = 0; oy < g.oh; ++oy) {
    float* dst = dpadded + oy * g.s * g.row();
    const float* d = dy + oy * g.ow * g.co;
    in_blocks<V::kPixels>(g.ow, [&]<int P>(std::int64_t ox) {
      input_grad_pixels<V, NI, P>(g, wt, tap_off, d + ox * g.co, dst + ox * g.s * g.c);
    });
  }
}

// Calls f.template operator()<V, NV>() with the register type for `channels` (a multiple of 8,
// at most 32) and the number of its vectors that hold them.
template <typename F>
void with_vectors(std::int64_t channels, F&& f) {
#if defined(__AVX512F__)
  if (channels % Avx512::kLanes == 0) {
    if (channels == 16) return f.template operator()<Avx512, 1>();
    return f.template operator()<Avx512, 2>();
  }
#endif
  switch (channels / kLanes) {
    case 1:
      return f.template operator()<Lanes8, 1>();
    case 2:
      return f.template operator()<Lanes8, 2>();
    case 3:
      return f.template operator()<Lanes8, 3>();
    default:
      return f.template operator()<Lanes8, 4>();
  }
}

bool fits_lanes(std::int64_t channels) {
  return channels % kLanes == 0 && channels >= kLanes && channels <= 4 * kLanes;
}

void require_fit(const Conv2d& conv, bool input_gradient, const char* what) {
  if (direct_conv_fits(conv, input_gradient)) return;
  throw InvalidArgument(std::string(what) + ": the direct kernels need out_channels" +
                        (input_gradient ? " and in_channels" : "") +
                        " in {8, 16, 24, 32}; this layer has " +
                        std::to_string(conv.in_shape().channels) + " in and " +
                        std::to_string(conv.out_shape().channels) + " out");
}

}  // namespace

bool direct_conv_fits(const Conv2d& conv, bool input_gradient) {
  return fits_lanes(conv.out_shape().channels) &&
         (!input_gradient || fits_lanes(conv.in_shape().channels));
}

void conv_forward_direct(const Conv2d& conv, const float* params, const ConstRef& x, Matrix& y,
                         ConvScratch& scratch) {
  require_fit(conv, false, "conv_forward_direct");
  const Geometry g = geometry_of(conv);
  if (x.rows() != conv.in_shape().size())
    throw InvalidArgument("conv_forward_direct: input has " + std::to_string(x.rows()) +
                          " rows, expected " + std::to_string(conv.in_shape().size()) + " (" +
                          std::to_string(g.h) + "x" + std::to_string(g.w) + "x" +
                          std::to_string(g.c) + ")");
  const float* w = params + conv.weight().offset;
  const float* bias = params + conv.bias().offset;
  scratch.padded.resize(static_cast<std::size_t>(g.padded_size()));
  y.resize(conv.out_shape().size(), x.cols());
  with_vectors(g.co, [&]<class V, int NV>() {
    for (std::int64_t b = 0; b < x.cols(); ++b) {
      pad_image(g, x.col(b).data(), scratch.padded.data());
      forward_image<V, NV>(g, w, bias, scratch.padded.data(), y.col(b).data());
    }
  });
}

void conv_backward_direct(const Conv2d& conv, const float* params, const ConstRef& x,
                          const ConstRef& dy, float* grads, Matrix* dx, ConvScratch& scratch) {
  require_fit(conv, dx != nullptr, "conv_backward_direct");
  const Geometry g = geometry_of(conv);
  if (x.rows() != conv.in_shape().size() || dy.rows() != conv.out_shape().size() ||
      dy.cols() != x.cols())
    throw InvalidArgument("conv_backward_direct: x is " + std::to_string(x.rows()) + " x " +
                          std::to_string(x.cols()) + " and dy " + std::to_string(dy.rows()) +
                          " x " + std::to_string(dy.cols()) + ", expected " +
                          std::to_string(conv.in_shape().size()) + " and " +
                          std::to_string(conv.out_shape().size()) + " rows, one column each");
  scratch.padded.resize(static_cast<std::size_t>(g.padded_size()));
  float* gw = grads + conv.weight().offset;
  float* gb = grads + conv.bias().offset;
  const std::vector<std::int64_t> weight_taps = tap_offsets(g, true);
  with_vectors(g.co, [&]<class V, int NV>() {
    for (std::int64_t b = 0; b < x.cols(); ++b) {
      pad_image(g, x.col(b).data(), scratch.padded.data());
      weight_grad_image<V, NV>(g, dy.col(b).data(), scratch.padded.data(), weight_taps.data(), gw,
                               gb);
    }
  });
  if (dx == nullptr) return;
  // The transpose is redone only when the weight changed since the last call: a worker's
  // backward passes between two updates see the same weight, and comparing 36 KB costs a tenth
  // of transposing it.
  const float* w = params + conv.weight().offset;
  const std::size_t wsize = static_cast<std::size_t>(g.k * g.k * g.co * g.c);
  if (scratch.wt_of.size() != wsize ||
      std::memcmp(scratch.wt_of.data(), w, sizeof(float) * wsize) != 0) {
    scratch.wt_of.assign(w, w + wsize);
    scratch.wt.resize(wsize);
    transpose_taps(g, w, scratch.wt.data());
  }
  scratch.dpadded.resize(static_cast<std::size_t>(g.padded_size()));
  dx->resize(conv.in_shape().size(), x.cols());
  const std::vector<std::int64_t> input_taps = tap_offsets(g, false);
  with_vectors(g.c, [&]<class V, int NI>() {
    for (std::int64_t b = 0; b < x.cols(); ++b) {
      input_grad_image<V, NI>(g, scratch.wt.data(), input_taps.data(), dy.col(b).data(),
                              scratch.dpadded.data());
      crop_image(g, scratch.dpadded.data(), dx->col(b).data());
    }
  });
}

}  // namespace shoal::nn
