#include "normalizers.h"

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "textures/simd16.h"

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

// ---- 16 lanes at a time ------------------------------------------------------------------------
//
// normalize_batch runs every method but Reference 16 vectors at a time, with the operations of
// normalize_one in the same order (the build uses -ffp-contract=off), so that a profile times the
// method and not a per-vector call: the same bits, which MathNormalize.BatchEqualsOneBitForBit
// checks. The reciprocal square root estimate is the SSE/AVX rsqrtps, the same table as rsqrtss
// (not AVX-512's 14-bit rsqrt14ps); fixed rounding is round_to_fixed per lane; fp16 rounding is
// F16C's conversion pair where the build has it (round to nearest even, overflow to inf,
// subnormals kept, like round_to_half; NaN lanes keep their input, as round_to_half does), else
// round_to_half per lane.
namespace {
using namespace simd16;  // (textures/simd16.h refuses clang with AVX-512)

vf vrsqrt_estimate(vf d) {
  alignas(64) float a[kW];
  d.copy_to(a, stdx::vector_aligned);
#if defined(__AVX512F__) && defined(__AVX512DQ__)
  // The two halves in registers (a zmm store then ymm loads would miss store forwarding).
  const __m512 v = _mm512_load_ps(a);
  const __m256 lo = _mm256_rsqrt_ps(_mm512_maskz_extractf32x8_ps(static_cast<__mmask8>(0xFF), v, 0));
  const __m256 hi = _mm256_rsqrt_ps(_mm512_maskz_extractf32x8_ps(static_cast<__mmask8>(0xFF), v, 1));
  const auto all = static_cast<__mmask16>(0xFFFF);
  _mm512_store_ps(a, _mm512_maskz_insertf32x8(all, _mm512_maskz_broadcast_f32x8(all, lo), hi, 1));
#elif defined(__AVX__)
  for (int k = 0; k < kW; k += 8) _mm256_store_ps(a + k, _mm256_rsqrt_ps(_mm256_load_ps(a + k)));
#else
  for (int k = 0; k < kW; k += 4) _mm_store_ps(a + k, _mm_rsqrt_ps(_mm_load_ps(a + k)));
#endif
  return vf(a, stdx::vector_aligned);
}

vf vbit_trick_rsqrt(vf d) {
  const vf half_d = 0.5f * d;
  alignas(64) float a[kW];
  alignas(64) uint32_t b[kW];
  d.copy_to(a, stdx::vector_aligned);
  std::memcpy(b, a, sizeof a);
  for (int k = 0; k < kW; ++k) b[k] = 0x5f3759dfu - (b[k] >> 1);
  std::memcpy(a, b, sizeof a);
  const vf y(a, stdx::vector_aligned);
  return y * (1.5f - half_d * y * y);
}

vf vround_to_half(vf x) {
  alignas(64) float a[kW];
  x.copy_to(a, stdx::vector_aligned);
#if defined(__F16C__) && defined(__AVX__)
  alignas(64) float r[kW];
  for (int k = 0; k < kW; k += 8)
    _mm256_store_ps(r + k, _mm256_cvtph_ps(_mm256_cvtps_ph(_mm256_load_ps(a + k), _MM_FROUND_TO_NEAREST_INT)));
  for (int k = 0; k < kW; ++k) a[k] = a[k] != a[k] ? a[k] : r[k];
#else
  for (float& v : a) v = round_to_half(v);
#endif
  return vf(a, stdx::vector_aligned);
}

vf vround_to_fixed(vf x) {
  alignas(64) float a[kW];
  x.copy_to(a, stdx::vector_aligned);
  for (float& v : a) v = round_to_fixed(v);
  return vf(a, stdx::vector_aligned);
}

template <vf (*R)(vf)>
void vwith_rounding(vf& x, vf& y, vf& z) {
  x = R(x), y = R(y), z = R(z);
  const vf d = R(R(R(x * x) + R(y * y)) + R(z * z));
  const vf r = R(1.0f / R(vsqrt(d)));
  x = R(x * r), y = R(y * r), z = R(z * r);
}

/// normalize_one(m, …) on 16 lanes, m not Reference.
void normalize16(MathNormalize m, vf& x, vf& y, vf& z) {
  const auto scale = [&](vf r) { x = x * r, y = y * r, z = z * r; };
  switch (m) {
    case MathNormalize::Float: scale(1.0f / vsqrt(x * x + y * y + z * z)); return;
    case MathNormalize::RsqrtEstimate: scale(vrsqrt_estimate(x * x + y * y + z * z)); return;
    case MathNormalize::RsqrtNewton: {
      const vf d = x * x + y * y + z * z;
      const vf r = vrsqrt_estimate(d);
      scale(r * (1.5f - 0.5f * d * r * r));
      return;
    }
    case MathNormalize::BitTrick: scale(vbit_trick_rsqrt(x * x + y * y + z * z)); return;
    case MathNormalize::Half: vwith_rounding<vround_to_half>(x, y, z); return;
    case MathNormalize::Fixed: vwith_rounding<vround_to_fixed>(x, y, z); return;
    case MathNormalize::Reference:
    case MathNormalize::None: return;
  }
}

/// normalize_batch, or with kRgba its range-compressed form 0.5 * n + 0.5 into out[c * n + i] with
/// alpha 1 (nx, ny, nz unused).
template <bool kRgba>
void batch(MathNormalize m, const float* x, const float* y, const float* z, int n, float* nx, float* ny, float* nz,
           float* out) {
  int i = 0;
  if (m != MathNormalize::Reference)
    for (; i + kW <= n; i += kW) {
      vf vx(x + i, stdx::element_aligned), vy(y + i, stdx::element_aligned), vz(z + i, stdx::element_aligned);
      normalize16(m, vx, vy, vz);
      if constexpr (kRgba) {
        (0.5f * vx + 0.5f).copy_to(out + i, stdx::element_aligned);
        (0.5f * vy + 0.5f).copy_to(out + n + i, stdx::element_aligned);
        (0.5f * vz + 0.5f).copy_to(out + 2 * n + i, stdx::element_aligned);
        vf(1.0f).copy_to(out + 3 * n + i, stdx::element_aligned);
      } else {
        vx.copy_to(nx + i, stdx::element_aligned);
        vy.copy_to(ny + i, stdx::element_aligned);
        vz.copy_to(nz + i, stdx::element_aligned);
      }
    }
  for (; i < n; ++i) {
    const auto r = normalize_one(m, x[i], y[i], z[i]);
    if constexpr (kRgba) {
      out[i] = 0.5f * r[0] + 0.5f, out[n + i] = 0.5f * r[1] + 0.5f, out[2 * n + i] = 0.5f * r[2] + 0.5f;
      out[3 * n + i] = 1.0f;
    } else {
      nx[i] = r[0], ny[i] = r[1], nz[i] = r[2];
    }
  }
}
}  // namespace

void normalize_batch(MathNormalize m, const float* x, const float* y, const float* z, int n, float* nx, float* ny,
                     float* nz) {
  batch<false>(m, x, y, z, n, nx, ny, nz, nullptr);
}

void normalize_batch_rgba(MathNormalize m, const float* x, const float* y, const float* z, int n, float* out) {
  batch<true>(m, x, y, z, n, nullptr, nullptr, nullptr, out);
}

}  // namespace tex
