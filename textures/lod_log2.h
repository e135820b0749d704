// log2 for the level of detail (lambda = log2(rho), GL 4.6 §8.14): one definition for the scalar
// reference and for the 16-lane fast path, so that both give the same bits on every machine,
// whatever the C library's log2f does (its results differ between libraries and versions, and a
// call per lane inside a batch loop spills every live vector register around it).
//
// x = 2^e * m with m in [sqrt(1/2), sqrt(2)); log2(x) = e + (2 / ln 2) * atanh(r), r = (m - 1) /
// (m + 1), |r| <= 0.1716, atanh as its odd series to r^13 (the next term is below 2^-39 of the
// sum), all in double, then rounded once to float. Zero, negative, infinite and NaN inputs give
// std::log2's exact special values (-inf, NaN, inf, NaN); subnormals are scaled by 2^23 first.
// Every operation is a plain IEEE double operation in a fixed order (no contraction:
// -ffp-contract=off), so the scalar and vector forms agree bit for bit;
// tests/textures/test_lod_log2.cpp checks that and the accuracy.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>
#endif

namespace tex {

namespace lod_log2_detail {
/// (2 / ln 2) / (2k + 1) for k = 0 … 6: the series' coefficients.
inline constexpr double kLn2 = 0.6931471805599453094172321214581766;
inline constexpr double kC[7] = {2.0 / kLn2,         2.0 / (3.0 * kLn2), 2.0 / (5.0 * kLn2),  2.0 / (7.0 * kLn2),
                                 2.0 / (9.0 * kLn2), 2.0 / (11.0 * kLn2), 2.0 / (13.0 * kLn2)};
inline constexpr uint32_t kSqrt2Bits = 0x3FB504F3u;  // the float nearest sqrt(2), below it
}  // namespace lod_log2_detail

/// log2(x) - shift for a positive normal float x: the exponent and mantissa split, the series in double.
inline float lod_log2_normal(uint32_t bits, int shift = 0) {
  using namespace lod_log2_detail;
  int e = static_cast<int>(bits >> 23) - 127 - shift;
  uint32_t mb = (bits & 0x007FFFFFu) | 0x3F800000u;  // m in [1, 2)
  if (mb > kSqrt2Bits) mb -= 0x00800000u, e += 1;    // m / 2 in (sqrt(1/2), 1)
  const double m = static_cast<double>(std::bit_cast<float>(mb));
  const double r = (m - 1.0) / (m + 1.0), r2 = r * r;
  double p = kC[6];
  for (int k = 5; k >= 0; --k) p = p * r2 + kC[k];
  return static_cast<float>(static_cast<double>(e) + p * r);
}

/// log2(x) for any float (see the file comment).
inline float lod_log2(float x) {
  if (!(x > 0.0f) || !(x < INFINITY)) return std::log2(x);  // -inf, NaN or inf: exact everywhere
  uint32_t bits = std::bit_cast<uint32_t>(x);
  if (bits < 0x00800000u) {  // subnormal: x * 2^23 is exact and normal
    return lod_log2_normal(std::bit_cast<uint32_t>(x * 0x1p23f), 23);
  }
  return lod_log2_normal(bits);
}

/// lod_log2 of 16 floats: out[i] = lod_log2(in[i]), bit for bit. With AVX-512 (F, DQ) the positive
/// normal lanes run 8 doubles at a time (the same operations in the same order); the other lanes,
/// and every lane without AVX-512, take lod_log2 itself.
inline void lod_log2_16(const float* in, float* out) {
#if defined(__AVX512F__) && defined(__AVX512DQ__)
  using namespace lod_log2_detail;
  const __mmask16 all = 0xFFFF;
  const __m512 x = _mm512_loadu_ps(in);
  const __m512i bits = _mm512_castps_si512(x);
  // Positive normal and finite: bits in [0x00800000, 0x7F800000).
  const __mmask16 normal = _mm512_cmplt_epu32_mask(_mm512_maskz_sub_epi32(all, bits, _mm512_set1_epi32(0x00800000)),
                                                    _mm512_set1_epi32(0x7F800000 - 0x00800000));
  __m512i e = _mm512_maskz_sub_epi32(all, _mm512_maskz_srli_epi32(all, bits, 23), _mm512_set1_epi32(127));
  __m512i mb = _mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(0x007FFFFF)), _mm512_set1_epi32(0x3F800000));
  const __mmask16 big = _mm512_cmpgt_epi32_mask(mb, _mm512_set1_epi32(static_cast<int>(kSqrt2Bits)));
  mb = _mm512_mask_sub_epi32(mb, big, mb, _mm512_set1_epi32(0x00800000));
  e = _mm512_mask_add_epi32(e, big, e, _mm512_set1_epi32(1));
  const __m512d one = _mm512_set1_pd(1.0);
  // Lanes 8h … 8h + 7 from their mantissas and exponents.
  const auto half = [&](__m256i m8, __m256i e8) {
    const __m512d m = _mm512_maskz_cvtps_pd(0xFF, _mm256_castsi256_ps(m8));
    const __m512d r = _mm512_div_pd(_mm512_sub_pd(m, one), _mm512_add_pd(m, one));
    const __m512d r2 = _mm512_mul_pd(r, r);
    __m512d p = _mm512_set1_pd(kC[6]);
    for (int k = 5; k >= 0; --k) p = _mm512_add_pd(_mm512_mul_pd(p, r2), _mm512_set1_pd(kC[k]));
    return _mm512_maskz_cvtpd_ps(0xFF, _mm512_add_pd(_mm512_maskz_cvtepi32_pd(0xFF, e8), _mm512_mul_pd(p, r)));
  };
  const __m256 lo = half(_mm512_maskz_extracti64x4_epi64(0xF, mb, 0), _mm512_maskz_extracti64x4_epi64(0xF, e, 0));
  const __m256 hi = half(_mm512_maskz_extracti64x4_epi64(0xF, mb, 1), _mm512_maskz_extracti64x4_epi64(0xF, e, 1));
  const __m512 lo16 = _mm512_maskz_insertf32x8(all, _mm512_setzero_ps(), lo, 0);
  _mm512_storeu_ps(out, _mm512_maskz_insertf32x8(all, lo16, hi, 1));
  if (normal != all) [[unlikely]]
    for (int i = 0; i < 16; ++i)
      if (!((normal >> i) & 1u)) out[i] = lod_log2(in[i]);
#else
  for (int i = 0; i < 16; ++i) out[i] = lod_log2(in[i]);
#endif
}

}  // namespace tex
