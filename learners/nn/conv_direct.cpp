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

// P output pixels (one stride apart) of NV * 8 channels: src is the padded image at the first
// pixel's top-left tap, dst the first pixel's outputs.
template <class V, int NV, int P>
inline void forward_pixels(const Geometry& g, const float* w, const float* bias, const float* src,
                           float* dst) {
  typename V::T acc[P][NV];
  for (int p = 0; p < P; ++p)
    for (int v = 0; v < NV; ++v) acc[p][v] = V::load(bias + v * V::kLanes);
  // One kernel row's taps (kx, c) are k * c consecutive floats of the padded row and k * c
  // consecutive weight columns.
  const std::int64_t run = g.k * g.c, step = g.s * g.c;
  for (std::int64_t ky = 0; ky < g.k; ++ky) {
    const float* xr = src + ky * g.row();
    const float* wr = w + ky * run * g.co;
    for (std::int64_t q = 0; q < run; ++q) {
      typename V::T wv[NV];
      for (int v = 0; v < NV; ++v) V::hold(wv[v] = V::load(wr + q * g.co + v * V::kLanes));
      for (int p = 0; p < P; ++p) {
        const typename V::T xv = V::broadcast(xr + p * step + q);
        for (int v = 0; v < NV; ++v) acc[p][v] = V::fma(wv[v], xv, acc[p][v]);
      }
    }
  }
  for (int p = 0; p < P; ++p)
    for (int v = 0; v < NV; ++v) V::store(dst + p * g.co + v * V::kLanes, acc[p][v]);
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

template <class V, int NV>
void forward_image(const Geometry& g, const float* w, const float* bias, const float* padded,
                   float* out) {
  for (std::int64_t oy = 0; oy < g.oh; ++oy) {
    const float* src = padded + oy * g.s * g.row();
    float* dst = out + oy * g.ow * g.co;
    in_blocks<V::kPixels>(g.ow, [&]<int P>(std::int64_t ox) {
      forward_pixels<V, NV, P>(g, w, bias, src + ox * g.s * g.c, dst + ox * g.co);
    });
  }
}

// The weight gradient of R consecutive taps (q0 .. q0 + R - 1 of kernel row ky) over one
// sample's pixels, added into their gradient columns gw.
template <class V, int NV, int R>
inline void weight_grad_taps(const Geometry& g, const float* dy, const float* padded,
                             std::int64_t ky, std::int64_t q0, float* gw) {
  typename V::T acc[R][NV];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) acc[r][v] = V::zero();
  for (std::int64_t oy = 0; oy < g.oh; ++oy) {
    const float* xr = padded + (oy * g.s + ky) * g.row() + q0;
    const float* d = dy + oy * g.ow * g.co;
    for (std::int64_t ox = 0; ox < g.ow; ++ox) {
      const float* xp = xr + ox * g.s * g.c;
      typename V::T xv[R];
      for (int r = 0; r < R; ++r) xv[r] = V::broadcast(xp + r);
      for (int v = 0; v < NV; ++v) {
        const typename V::T dv = V::load(d + ox * g.co + v * V::kLanes);
        for (int r = 0; r < R; ++r) acc[r][v] = V::fma(dv, xv[r], acc[r][v]);
      }
    }
  }
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) {
      float* o = gw + r * g.co + v * V::kLanes;
      V::store(o, V::add(V::load(o), acc[r][v]));
    }
}

template <class V, int NV>
void weight_grad_image(const Geometry& g, const float* dy, const float* padded, float* gw,
                       float* gb) {
  const std::int64_t run = g.k * g.c;
  for (std::int64_t ky = 0; ky < g.k; ++ky) {
    float* row = gw + ky * run * g.co;
    std::int64_t q = 0;
    for (; q + V::kTaps <= run; q += V::kTaps)
      weight_grad_taps<V, NV, V::kTaps>(g, dy, padded, ky, q, row + q * g.co);
    for (; q < run; ++q) weight_grad_taps<V, NV, 1>(g, dy, padded, ky, q, row + q * g.co);
  }
  typename V::T acc[NV];
  for (int v = 0; v < NV; ++v) acc[v] = V::zero();
  for (std::int64_t p = 0; p < g.oh * g.ow; ++p)
    for (int v = 0; v < NV; ++v) acc[v] = V::add(acc[v], V::load(dy + p * g.co + v * V::kLanes));
  for (int v = 0; v < NV; ++v)
    V::store(gb + v * V::kLanes, V::add(V::load(gb + v * V::kLanes), acc[v]));
}

// The weight as k*k taps of (out_channels x in_channels), in_channels fastest.
void transpose_taps(const Geometry& g, const float* w, float* wt) {
  for (std::int64_t tap = 0; tap < g.k * g.k; ++tap)
    for (std::int64_t ci = 0; ci < g.c; ++ci)
      for (std::int64_t o = 0; o < g.co; ++o)
        wt[(tap * g.co + o) * g.c + ci] = w[(tap * g.c + ci) * g.co + o];
}

// The input gradient of P output pixels (one stride apart) with NI * 8 input channels: d is the
// first pixel's output gradient, dst the padded gradient image at its top-left tap.
template <class V, int NI, int P>
inline void input_grad_pixels(const Geometry& g, const float* wt, const float* d, float* dst) {
  for (std::int64_t ky = 0; ky < g.k; ++ky) {
    for (std::int64_t kx = 0; kx < g.k; ++kx) {
      const float* wtap = wt + (ky * g.k + kx) * g.co * g.c;
      typename V::T acc[P][NI];
      for (int p = 0; p < P; ++p)
        for (int v = 0; v < NI; ++v) acc[p][v] = V::zero();
      for (std::int64_t o = 0; o < g.co; ++o) {
        typename V::T wv[NI];
        for (int v = 0; v < NI; ++v) V::hold(wv[v] = V::load(wtap + o * g.c + v * V::kLanes));
        for (int p = 0; p < P; ++p) {
          const typename V::T dv = V::broadcast(d + p * g.co + o);
          for (int v = 0; v < NI; ++v) acc[p][v] = V::fma(wv[v], dv, acc[p][v]);
        }
      }
      // The pixels' taps land on different input pixels, added one pixel after the other.
      for (int p = 0; p < P; ++p) {
        float* o = dst + ky * g.row() + (p * g.s + kx) * g.c;
        for (int v = 0; v < NI; ++v)
          V::store(o + v * V::kLanes, V::add(V::load(o + v * V::kLanes), acc[p][v]));
      }
    }
  }
}

template <class V, int NI>
void input_grad_image(const Geometry& g, const float* wt, const float* dy, float* dpadded) {
  std::fill(dpadded, dpadded + g.padded_size(), 0.0f);
  for (std::int64_t oy = 0; oy < g.oh; ++oy) {
    float* dst = dpadded + oy * g.s * g.row();
    const float* d = dy + oy * g.ow * g.co;
    in_blocks<V::kPixels>(g.ow, [&]<int P>(std::int64_t ox) {
      input_grad_pixels<V, NI, P>(g, wt, d + ox * g.co, dst + ox * g.s * g.c);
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
  with_vectors(g.co, [&]<class V, int NV>() {
    for (std::int64_t b = 0; b < x.cols(); ++b) {
      pad_image(g, x.col(b).data(), scratch.padded.data());
      weight_grad_image<V, NV>(g, dy.col(b).data(), scratch.padded.data(), gw, gb);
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
  with_vectors(g.c, [&]<class V, int NI>() {
    for (std::int64_t b = 0; b < x.cols(); ++b) {
      input_grad_image<V, NI>(g, scratch.wt.data(), dy.col(b).data(), scratch.dpadded.data());
      crop_image(g, scratch.dpadded.data(), dx->col(b).data());
    }
  });
}

}  // namespace shoal::nn
