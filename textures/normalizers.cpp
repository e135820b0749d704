#include "normalizers.h"

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <cstring>

namespace tex {

namespace {
constexpr std::string_view kNames[] = {"float", "reference", "rsqrt", "rsqrt-newton",
                                       "bit-trick", "half", "fixed", "none"};
}

std::string_view to_string(MathNormalize m) { return kNames[static_cast<int>(m)]; }
bool parse(std::string_view s, MathNormalize& m) {
  for (int i = 0; i < static_cast<int>(std::size(kNames)); ++i)
    if (s == kNames[i]) {
      m = static_cast<MathNormalize>(i);
      return true;
    }
  return false;
}

float round_to_half(float x) {
  if (std::isnan(x)) return x;
  const float a = std::fabs(x);
  if (a >= 65520.0f) return std::copysign(INFINITY, x);  // 65504 + half an ulp rounds to inf
  if (a < 0x1p-14f) {
    // Subnormal half: multiples of 2^-24. x * 2^24 is exact; nearbyint rounds ties to even.
    return std::nearbyint(x * 0x1p24f) * 0x1p-24f;
  }
  // Normal half: keep 10 of the 23 mantissa bits, round to nearest, ties to even.
  uint32_t b = std::bit_cast<uint32_t>(x);
  const uint32_t lsb = (b >> 13) & 1u;
  b += 0x0FFFu + lsb;
  b &= ~0x1FFFu;
  return std::bit_cast<float>(b);
}

float round_to_fixed(float x) {
  if (std::isnan(x)) return 0.0f;
  float q = std::nearbyint(x * 1024.0f);
  q = q < -2048.0f ? -2048.0f : (q > 2047.0f ? 2047.0f : q);
  return q * (1.0f / 1024.0f);
}

namespace {

float rsqrt_estimate(float d) { return _mm_cvtss_f32(_mm_rsqrt_ss(_mm_set_ss(d))); }

float bit_trick_rsqrt(float d) {
  const float half_d = 0.5f * d;
  uint32_t i = std::bit_cast<uint32_t>(d);
  i = 0x5f3759dfu - (i >> 1);
  float y = std::bit_cast<float>(i);
  return y * (1.5f - half_d * y * y);
}

template <float (*R)(float)>
std::array<float, 3> with_rounding(float x, float y, float z) {
  x = R(x), y = R(y), z = R(z);
  const float d = R(R(R(x * x) + R(y * y)) + R(z * z));
  const float r = R(1.0f / R(std::sqrt(d)));
  return {R(x * r), R(y * r), R(z * r)};
}

}  // namespace

std::array<float, 3> normalize_one(MathNormalize m, float x, float y, float z) {
  switch (m) {
    case MathNormalize::Float: {
      const float r = 1.0f / std::sqrt(x * x + y * y + z * z);
      return {x * r, y * r, z * r};
    }
    case MathNormalize::Reference: {
      const double dx = x, dy = y, dz = z;
      // Scale by the largest magnitude first so tiny and huge vectors neither underflow nor overflow.
      const double s = std::fmax(std::fabs(dx), std::fmax(std::fabs(dy), std::fabs(dz)));
      if (!(s > 0.0) || !std::isfinite(s)) {
        // fmax drops a NaN operand, so test the components: any NaN gives NaN (also beside an inf).
        if (std::isnan(dx) || std::isnan(dy) || std::isnan(dz)) return {NAN, NAN, NAN};
        if (s == 0.0) return {0.0f, 0.0f, 0.0f};
        // Infinite components: the unit vector along the infinite ones (each ±1/sqrt(count)).
        const int k = std::isinf(dx) + std::isinf(dy) + std::isinf(dz);
        const float e = static_cast<float>(1.0 / std::sqrt(static_cast<double>(k)));
        return {std::isinf(dx) ? std::copysign(e, x) : 0.0f, std::isinf(dy) ? std::copysign(e, y) : 0.0f,
                std::isinf(dz) ? std::copysign(e, z) : 0.0f};
      }
      const double ux = dx / s, uy = dy / s, uz = dz / s;
      const double len = std::sqrt(ux * ux + uy * uy + uz * uz);
      return {static_cast<float>(ux / len), static_cast<float>(uy / len), static_cast<float>(uz / len)};
    }
    case MathNormalize::RsqrtEstimate: {
      const float r = rsqrt_estimate(x * x + y * y + z * z);
      return {x * r, y * r, z * r};
    }
    case MathNormalize::RsqrtNewton: {
      const float d = x * x + y * y + z * z;
      float r = rsqrt_estimate(d);
      r = r * (1.5f - 0.5f * d * r * r);
      return {x * r, y * r, z * r};
    }
    case MathNormalize::BitTrick: {
      const float r = bit_trick_rsqrt(x * x + y * y + z * z);
      return {x * r, y * r, z * r};
    }
    case MathNormalize::Half: return with_rounding<round_to_half>(x, y, z);
    case MathNormalize::Fixed: return with_rounding<round_to_fixed>(x, y, z);
    case MathNormalize::None: return {x, y, z};
  }
  return {x, y, z};
}

void normalize_batch(MathNormalize m, const float* x, const float* y, const float* z, int n, float* nx, float* ny,
                     float* nz) {
  for (int i = 0; i < n; ++i) {
    const auto r = normalize_one(m, x[i], y[i], z[i]);
    nx[i] = r[0], ny[i] = r[1], nz[i] = r[2];
  }
}

}  // namespace tex
