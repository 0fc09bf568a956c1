// The encoder's two convolution paths: which layers take the direct kernels, the direct encoder
// against the im2col + GEMM reference (latents and parameter gradients), and latents that do not
// depend on how images are batched, on either path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/rng.h"
#include "learners/world_model/model.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

constexpr std::int64_t kImages = 11;  // two blocks of 4 and a partial one on the im2col path

ModelShape shape_with(std::int64_t channels) { return {4, 16, channels, 16}; }

std::vector<std::uint8_t> random_pixels(std::int64_t n, std::uint64_t seed) {
  std::vector<std::uint8_t> p(n * 784);
  CounterRng rng(seed, 0, 0, RngStream::Bench);
  for (auto& v : p) v = static_cast<std::uint8_t>(rng.uniform_int(256));
  return p;
}

std::vector<const std::uint8_t*> rows_of(const std::vector<std::uint8_t>& pixels,
                                         const std::vector<std::int64_t>& ids) {
  std::vector<const std::uint8_t*> rows;
  for (std::int64_t id : ids) rows.push_back(pixels.data() + id * 784);
  return rows;
}

// The latents of `ids` encoded in one call.
std::vector<float> encode_ids(const WorldModel& m, const ParamVector& params,
                              const std::vector<std::uint8_t>& pixels,
                              const std::vector<std::int64_t>& ids) {
  const auto rows = rows_of(pixels, ids);
  std::vector<float> z(m.shape().latent * ids.size());
  EncoderCache cache;
  m.encode(params.data(), rows.data(), static_cast<std::int64_t>(ids.size()), z.data(), cache);
  return z;
}

TEST(EncoderKernels, ChannelCountPicksTheKernels) {
  for (std::int64_t ch : {8, 16, 24, 32}) {
    const WorldModel m(shape_with(ch));
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(m.direct_conv(k)) << ch << " channels, conv" << k + 1;
  }
  for (std::int64_t ch : {1, 4, 12, 40}) {
    const WorldModel m(shape_with(ch));
    for (int k = 0; k < 3; ++k) EXPECT_FALSE(m.direct_conv(k)) << ch << " channels, conv" << k + 1;
  }
  const WorldModel forced(shape_with(32), ConvKernels::Im2col);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(forced.direct_conv(k));
}

// max |got - want| over the largest |want|, over [begin, end).
double relative_error(const float* got, const float* want, std::int64_t begin, std::int64_t end) {
  double diff = 0, scale = 0;
  for (std::int64_t i = begin; i < end; ++i) {
    diff = std::max(diff, static_cast<double>(std::abs(got[i] - want[i])));
    scale = std::max(scale, static_cast<double>(std::abs(want[i])));
  }
  return scale > 0 ? diff / scale : diff;
}

// The direct kernels and im2col + GEMM compute the same sums in another order (taps in (ky, kx,
// c) order against the GEMM's blocked depth; one image's pixels at a time against the GEMM's
// panels), so they agree to float rounding, not bit for bit. Measured: at most 1e-6 of each
// tensor's largest value (conv2's and conv3's sums run over 800 taps, their weight gradients over
// 49-196 pixels of 11 images); 1e-5 leaves room for that and still catches a dropped tap, image
// or bias, each of which moves some result by far more.
class DirectAgainstIm2col : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(DirectAgainstIm2col, LatentsAndParameterGradients) {
  const WorldModel direct(shape_with(GetParam()));
  const WorldModel reference(shape_with(GetParam()), ConvKernels::Im2col);
  ASSERT_TRUE(direct.direct_conv(0) && direct.direct_conv(1) && direct.direct_conv(2));
  const ParamVector params = testing::random_params(direct, 5);
  const auto pixels = random_pixels(kImages, 6);
  const auto rows = rows_of(pixels, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  const std::int64_t lat = direct.shape().latent;
  nn::Matrix dz(lat, kImages);
  CounterRng rng(7, 0, 0, RngStream::Bench);
  for (std::int64_t i = 0; i < dz.size(); ++i) dz.data()[i] = rng.uniform_float() - 0.5f;

  const auto run = [&](const WorldModel& m, std::vector<float>& z, ParamVector& grads) {
    EncoderCache cache;
    z.resize(lat * kImages);
    m.encode(params.data(), rows.data(), kImages, z.data(), cache);
    grads.assign(params.size(), 0.0f);
    m.encoder_backward(params.data(), cache, dz, grads.data());
  };
  std::vector<float> z, z_ref;
  ParamVector g, g_ref;
  run(direct, z, g);
  run(reference, z_ref, g_ref);
  EXPECT_LT(relative_error(z.data(), z_ref.data(), 0, lat * kImages), 1e-5);
  // Tensor by tensor, so that a small one is not hidden by a large one's scale.
  for (const auto& t : direct.layout().tensors()) {
    if (t.offset >= direct.encoder_end()) break;
    EXPECT_LT(relative_error(g.data(), g_ref.data(), t.offset, t.offset + t.size()), 1e-5)
        << t.name;
  }
  // Only E has parameters here: T and G get no gradient from encoder_backward.
  for (std::size_t i = direct.encoder_end(); i < g.size(); ++i) ASSERT_EQ(g[i], 0.0f);
}

// 8 and 24 channels take the 8-lane kernels, 16 and 32 the 16-lane ones where the CPU has
// AVX-512.
INSTANTIATE_TEST_SUITE_P(Channels, DirectAgainstIm2col, ::testing::Values(8, 16, 24, 32));

// An image's latent is the same bits whatever images share its call and wherever it sits: on
// the direct path (8 and 32 channels) and on the im2col path with its padded blocks (4). Calls
// of 1-3 images and of 7 check fc's columns padded to whole GEMM panels.
class EncoderBatching : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(EncoderBatching, LatentDoesNotDependOnTheBatch) {
  const WorldModel m(shape_with(GetParam()));
  const ParamVector params = testing::random_params(m, 9);
  const auto pixels = random_pixels(13, 10);
  const std::int64_t lat = m.shape().latent;
  std::vector<std::int64_t> all(13);
  for (std::int64_t i = 0; i < 13; ++i) all[i] = i;
  const auto full = encode_ids(m, params, pixels, all);
  std::vector<std::vector<std::int64_t>> batches = {{6},
                                                    {6, 6},
                                                    {5, 6, 7},
                                                    {5, 6, 7, 8},
                                                    {3, 4, 5, 6, 7, 8, 9},
                                                    {12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0}};
  batches.emplace_back();  // 70 images, each of the 13 several times
  for (std::int64_t i = 0; i < 70; ++i) batches.back().push_back((i * 5) % 13);
  for (const auto& ids : batches) {
    const auto z = encode_ids(m, params, pixels, ids);
    for (std::size_t k = 0; k < ids.size(); ++k)
      ASSERT_EQ(0, std::memcmp(z.data() + k * lat, full.data() + ids[k] * lat, lat * 4))
          << "image " << ids[k] << " at position " << k << " of " << ids.size();
  }
}

INSTANTIATE_TEST_SUITE_P(Channels, EncoderBatching, ::testing::Values(4, 8, 32));

}  // namespace
}  // namespace shoal::wm
