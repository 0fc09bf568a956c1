#pragma once
// exp, sigmoid and tanh in plain float arithmetic, so that loops over them vectorise and give the
// same bits in the vector body and the scalar remainder (libm's entry points differ there).
// exp: Cody-Waite reduction by ln 2, degree-6 polynomial, within ~2 ulp on [-87, 88]; inputs are
// clamped to that range. sigmoid and tanh are built from it (tanh(x) = 2 sigmoid(2x) - 1, so its
// error near 0 is absolute, ~1e-7, not relative).

#include <bit>
#include <cstdint>

namespace shoal::wm {

inline float exp_poly(float x) {
  x = x < -87.0f ? -87.0f : (x > 88.0f ? 88.0f : x);
  constexpr float kLog2e = 1.44269504088896341f;
  constexpr float kLn2Hi = 0.693359375f;
  constexpr float kLn2Lo = -2.12194440e-4f;
  constexpr float kRound = 0x1.8p23f;
  const float n = (x * kLog2e + kRound) - kRound;
  const float r = (x - n * kLn2Hi) - n * kLn2Lo;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float e = (p * r) * r + r + 1.0f;
  const auto bits = static_cast<std::uint32_t>(static_cast<std::int32_t>(n) + 127) << 23;
  return e * std::bit_cast<float>(bits);
}

inline float sigmoid_poly(float x) { return 1.0f / (1.0f + exp_poly(-x)); }
inline float tanh_poly(float x) { return 2.0f / (1.0f + exp_poly(-2.0f * x)) - 1.0f; }

}  // namespace shoal::wm
