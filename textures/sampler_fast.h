// The texture units' 16-lane fast path: the pieces a batch of 16 lookups is built from, and the
// inline entry points that a fragment program's batch loop calls directly (programs/cg.h), so that
// the usual lookups of the Chapter 8 scenes (a magnified RGB8 normal map, a normalization cube map
// without mipmaps, math normalize) compile into the loop instead of going through sample2D /
// sampleCube. Internal to cgpipe (textures/ and programs/cg.h); the contract is sampler.h.
//
// RGB8 / RGBA8 (no sRGB), REPEAT on power-of-two sizes or CLAMP_TO_EDGE, non-seamless cubes: 16
// lanes at a time as std::experimental::simd vectors (one AVX-512 register, two AVX2 or four SSE
// registers), texels from Texture2D::packed() (one uint32 per texel, so a texel fetch is one
// gather element; with AVX-512 a bilinear pair is one 64-bit element, see vgather_bilinear) or,
// for the inline lookups of RGB8 from a window of rows, from the decoded planes unorm_planes()
// (vwindow_planes), and level sizes from packed_levels() (built with the texture, not per call).
// Every lane performs the float operations of the scalar path (sampler.cpp), in the same order
// (-ffp-contract=off), so the bits are the same:
//   - floor / multiply / subtract of the coordinates as linear_axis and nearest_axis;
//   - wrapping done on the integer-valued float floor(u): REPEAT (size 2^k) as
//     fl − size · floor(fl · 2^−k), exact and equal to the int64 (k & (size − 1)), also when the
//     to_index clamp at ±4e18 applies (both give 0 there); CLAMP_TO_EDGE as clamp(fl, 0, size − 1);
//     with AVX-512, where these equal integer operations on floor(u) as an int32 (int_wraps), in
//     those instead;
//   - byte / 255.0f is the kUnorm8 table's value (the table is that division);
//   - the level choice is choose_levels itself, once per quad.
// The reason, and the remedy, are in pipeline/lanes.h.
// (textures/simd16.h refuses clang with AVX-512.)
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <experimental/simd>
#include <type_traits>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "pipeline/counters.h"
#include "pipeline/lanes.h"
#include "textures/lod_log2.h"
#include "textures/sampler.h"
#include "textures/simd16.h"
#include "textures/texture.h"

// The per-lane helpers must inline into the lane loop (returning small structs through memory
// otherwise costs a store-forwarding stall per call).
#define CGT_INLINE [[gnu::always_inline]] inline

namespace tex::fast {

using namespace simd16;

inline constexpr int kMaxLevels = 16;  // 16384 = 2^14: at most 15 levels; PackedLevels' slots per face

CGT_INLINE bool filter_is_linear(Filter f) {
  return f == Filter::Linear || f == Filter::LinearMipmapNearest || f == Filter::LinearMipmapLinear;
}
inline bool filter_has_mip(Filter f) { return f != Filter::Nearest && f != Filter::Linear; }

inline bool needs_lod(const SamplerState& st, int levels) {
  // Without mipmaps and with one texel filter for min and mag the LOD cannot change the result.
  if (levels > 1 && filter_has_mip(st.min_filter)) return true;
  return filter_is_linear(st.min_filter) != filter_is_linear(st.mag_filter);
}


#if defined(__AVX512F__)
using cg::simd512::as_vf;
using cg::simd512::as_vi;
using cg::simd512::m512;
using cg::simd512::m512i;
#endif

CGT_INLINE vf vload(const float* p) { return vf(p, stdx::element_aligned); }

/// floor on 16 lanes. With AVX-512 through the masked roundscale (stdx::floor's unmasked one
/// trips GCC 12's -Wuninitialized inside the intrinsic header).
CGT_INLINE vf vfloor(vf x) {
#if defined(__AVX512F__)
  alignas(64) float a[kW];
  x.copy_to(a, stdx::vector_aligned);
  _mm512_store_ps(a, _mm512_mask_roundscale_ps(_mm512_setzero_ps(), 0xFFFF, _mm512_load_ps(a),
                                               _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
  return vf(a, stdx::vector_aligned);
#else
  return stdx::floor(x);
#endif
}

/// sanitize() on 16 lanes: NaN -> 0, then clamp to ±1e30.
CGT_INLINE vf vsanitize(vf c) {
#if defined(__AVX512F__)
  // When no lane is NaN or beyond ±1e30 (the usual batch) nothing changes: one comparison of |c|
  // decides that, where the selections below cost six operations.
  const __m512 a = _mm512_maskz_andnot_ps(0xFFFF, _mm512_set1_ps(-0.0f), m512(c));
  if (_mm512_cmp_ps_mask(a, _mm512_set1_ps(1e30f), _CMP_LE_OQ) == 0xFFFF) [[likely]] return c;
#endif
  where(!(c == c), c) = 0.0f;
  where(c < -1e30f, c) = -1e30f;
  where(c > 1e30f, c) = 1e30f;
  return c;
}

/// One wrapped index from an integer-valued float.
template <Wrap W>
CGT_INLINE vi vwrap(vf fl, vf fsz, vf inv) {
  if constexpr (W == Wrap::Repeat) {
    return stdx::static_simd_cast<vi>(fl - fsz * vfloor(fl * inv));
  } else {
    vf c = fl;
    where(fl < 0.0f, c) = 0.0f;
    const vf m = fsz - 1.0f;
    where(c > m, c) = m;
    return stdx::static_simd_cast<vi>(c);
  }
}
/// The index after i0 = vwrap(fl): i0 + 1 wrapped.
template <Wrap W>
CGT_INLINE vi vwrap_next(vf fl, vi i0, vi size, vf fsz) {
  if constexpr (W == Wrap::Repeat) {
    (void)fl, (void)fsz;
    return (i0 + 1) & (size - 1);
  } else {
    (void)i0, (void)size;
    return vwrap<W>(fl + 1.0f, fsz, fsz);
  }
}

/// out[i] = base[idx[i]] for 16 lanes: one AVX-512 gather, or AVX2 two, or a scalar loop.
CGT_INLINE void gather16(const int32_t* __restrict base, const int32_t* __restrict idx, int32_t* __restrict out) {
#if defined(__AVX512F__)
  // The masked forms: GCC 12 warns (-Wuninitialized) inside the unmasked ones.
  _mm512_store_si512(out, _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xFFFF, _mm512_load_si512(idx), base, 4));
#elif defined(__AVX2__)
  for (int k = 0; k < kW; k += 8)
    _mm256_store_si256(reinterpret_cast<__m256i*>(out + k),
                       _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), base,
                                                   _mm256_load_si256(reinterpret_cast<const __m256i*>(idx + k)),
                                                   _mm256_set1_epi32(-1), 4));
#else
  for (int i = 0; i < kW; ++i) out[i] = base[idx[i]];
#endif
}
CGT_INLINE vi vgather(const int32_t* base, vi idx) {
  alignas(64) int32_t i[kW], o[kW];
  idx.copy_to(i, stdx::vector_aligned);
  gather16(base, i, o);
  return vi(o, stdx::vector_aligned);
}
CGT_INLINE vf vgather(const float* base, vi idx) {
  alignas(64) int32_t i[kW];
  alignas(64) float o[kW];
  idx.copy_to(i, stdx::vector_aligned);
  gather16(reinterpret_cast<const int32_t*>(base), i, reinterpret_cast<int32_t*>(o));
  return vf(o, stdx::vector_aligned);
}

/// The 4 bilinear texels of 16 lanes: p00 = base[row0 + x0], p10 = base[row0 + x1], p01 =
/// base[row1 + x0], p11 = base[row1 + x1]. With AVX-512 each row's pair is one 64-bit element
/// (two gathers of 8 per row, at row + x0: the low dword is base[row + x0], the high one
/// base[row + x0 + 1], which the zero pad after the last texel keeps in bounds), split into its
/// low and high dwords; lanes where x1 != x0 + 1 (a REPEAT wrap, CLAMP_TO_EDGE at an edge, width
/// 1) then gather base[row + x1] in one masked dword gather per row, skipped when there are none.
/// Four dword gathers otherwise.
CGT_INLINE void vgather_bilinear(const int32_t* base, vi row0, vi row1, vi x0, vi x1, vi& p00, vi& p10, vi& p01,
                                 vi& p11) {
#if defined(__AVX512F__)
  alignas(64) int32_t r0[kW], r1[kW], e0[kW], e1[kW], a[kW], b[kW];
  (row0 + x0).copy_to(r0, stdx::vector_aligned);
  (row1 + x0).copy_to(r1, stdx::vector_aligned);
  (row0 + x1).copy_to(e0, stdx::vector_aligned);
  (row1 + x1).copy_to(e1, stdx::vector_aligned);
  x0.copy_to(a, stdx::vector_aligned);
  x1.copy_to(b, stdx::vector_aligned);
  // The masked and zero-masked forms throughout: GCC 12 warns (-Wuninitialized) inside the others.
  const __m512i zero = _mm512_setzero_si512();
  const __m512i even = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i odd = _mm512_set_epi32(31, 29, 27, 25, 23, 21, 19, 17, 15, 13, 11, 9, 7, 5, 3, 1);
  const __mmask16 all = 0xFFFF;
  const __mmask16 fix = _mm512_cmpneq_epi32_mask(
      _mm512_load_si512(b), _mm512_maskz_add_epi32(all, _mm512_load_si512(a), _mm512_set1_epi32(1)));
  // idx: row + x0 per lane, idx1: row + x1.
  const auto row_pair = [&](const int32_t* idx, const int32_t* idx1, vi& lo, vi& hi) {
    const __m512i q0 = _mm512_mask_i32gather_epi64(zero, static_cast<__mmask8>(0xFF),
                                                   _mm256_load_si256(reinterpret_cast<const __m256i*>(idx)), base, 4);
    const __m512i q1 = _mm512_mask_i32gather_epi64(
        zero, static_cast<__mmask8>(0xFF), _mm256_load_si256(reinterpret_cast<const __m256i*>(idx + 8)), base, 4);
    alignas(64) int32_t l[kW], h[kW];
    _mm512_store_si512(l, _mm512_maskz_permutex2var_epi32(all, q0, even, q1));
    __m512i vh = _mm512_maskz_permutex2var_epi32(all, q0, odd, q1);
    if (fix != 0) vh = _mm512_mask_i32gather_epi32(vh, fix, _mm512_load_si512(idx1), base, 4);
    _mm512_store_si512(h, vh);
    lo = vi(l, stdx::vector_aligned);
    hi = vi(h, stdx::vector_aligned);
  };
  row_pair(r0, e0, p00, p10);
  row_pair(r1, e1, p01, p11);
#else
  p00 = vgather(base, row0 + x0), p10 = vgather(base, row0 + x1);
  p01 = vgather(base, row1 + x0), p11 = vgather(base, row1 + x1);
#endif
}

/// The same 4 bilinear texels when every lane's footprint lies in one window of 4 rows of one
/// level (w x h texels): the window starts at lane 0's row minus one, and its rows are vector loads
/// (rows outside the level are never loaded: no lane indexes them). Not at the lanes' least row:
/// that holds more of the torus's batches (74 % / 82 % instead of 48 % / 72 % at 1024²) but
/// measured up to 8 % slower on the walls, whose loads then wait for a reduction (bench/README.md).
/// The texels are the ones the gathers would fetch, so nothing changes in the result. False
/// (nothing written) when some lane lies outside the window or on another face (offset), and
/// without AVX-512.
///   - kNarrow (cube faces): 4 rows x 8 texels from lane 0's column minus 3, moved inside the level
///     (w >= 8), as one 32-entry table: one permute per texel vector. A face's texels span many
///     pixels, so a batch's 16 lanes mostly lie within a texel or two of each other.
///   - otherwise (2D levels): 4 rows x 16 texels from lane 0's column minus 7 (w >= 16), as two
///     32-entry tables (rows 0-1 and 2-3): two permutes and a blend per texel vector.
/// Either costs fewer micro-operations than the two 64-bit gathers per row it replaces. In the
/// walls 97–99 % of the batches of either lookup take it; in the torus 48 % (1024²) to 81 %
/// (2048²) of the normal map's and 72 % to 91 % of the cube's (counted 2026-12-21). vwindow_planes
/// checks the same window, written out again: one helper for both (the checks returned in a
/// struct of vectors, the packed texels permuted as floats) measured 6–11 % slower on the walls.
template <bool kNarrow>
CGT_INLINE bool vwindow_bilinear(const int32_t* base, int w, int h, vi off, vi x0, vi x1, vi y0, vi y1, vi& p00,
                                 vi& p10, vi& p01, vi& p11) {
#if defined(__AVX512F__)
  constexpr int kCols = kNarrow ? 8 : 16;
  if (w < kCols) [[unlikely]] return false;
  const __mmask16 all = 0xFFFF;
  alignas(64) int32_t o[kW], a0[kW], a1[kW], b0[kW], b1[kW];
  off.copy_to(o, stdx::vector_aligned);
  const __m512i vo = _mm512_load_si512(o);
  if (_mm512_cmpneq_epi32_mask(vo, _mm512_set1_epi32(o[0])) != 0) [[unlikely]] return false;  // another face
  x0.copy_to(a0, stdx::vector_aligned), x1.copy_to(a1, stdx::vector_aligned);
  y0.copy_to(b0, stdx::vector_aligned), y1.copy_to(b1, stdx::vector_aligned);
  const int xb = std::clamp(a0[0] - (kCols / 2 - 1), 0, w - kCols), yb = b0[0] - 1;
  const __m512i vxb = _mm512_set1_epi32(xb), vyb = _mm512_set1_epi32(yb);
  // Window coordinates; a lane outside it has one below 0 (its high bits set) or above kCols - 1
  // (3 for rows).
  const __m512i lx0 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(a0), vxb);
  const __m512i lx1 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(a1), vxb);
  const __m512i ly0 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(b0), vyb);
  const __m512i ly1 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(b1), vyb);
  if (_mm512_test_epi32_mask(_mm512_or_si512(lx0, lx1), _mm512_set1_epi32(~(kCols - 1))) != 0 ||
      _mm512_test_epi32_mask(_mm512_or_si512(ly0, ly1), _mm512_set1_epi32(~3)) != 0)
    [[unlikely]] return false;
  const auto row_at = [&](int k) { return base + o[0] + static_cast<ptrdiff_t>(yb + k) * w + xb; };
  const auto row_ok = [&](int k) { return yb + k >= 0 && yb + k < h; };
  const auto out = [](__m512i v) {
    alignas(64) int32_t r[kW];
    _mm512_store_si512(r, v);
    return vi(r, stdx::vector_aligned);
  };
  if constexpr (kNarrow) {
    // Window row k is entries 8k … 8k + 7 of the table (T01: rows 0-1, T23: rows 2-3).
    const auto row8 = [&](int k) {
      return row_ok(k) ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row_at(k))) : _mm256_setzero_si256();
    };
    const auto table = [&](int k) {  // rows k and k + 1 (masked forms: GCC 12 warns in the others)
      const __m512i lo = _mm512_maskz_inserti64x4(0xFF, _mm512_setzero_si512(), row8(k), 0);
      return _mm512_maskz_inserti64x4(0xFF, lo, row8(k + 1), 1);
    };
    const __m512i T01 = table(0);
    const __m512i T23 = table(2);
    const __m512i r0 = _mm512_maskz_slli_epi32(all, ly0, 3), r1 = _mm512_maskz_slli_epi32(all, ly1, 3);
    const auto fetch = [&](__m512i lx, __m512i r) {
      return out(_mm512_maskz_permutex2var_epi32(all, T01, _mm512_or_si512(lx, r), T23));
    };
    p00 = fetch(lx0, r0), p10 = fetch(lx1, r0), p01 = fetch(lx0, r1), p11 = fetch(lx1, r1);
  } else {
    __m512i R[4];
    for (int k = 0; k < 4; ++k) R[k] = row_ok(k) ? _mm512_loadu_si512(row_at(k)) : _mm512_setzero_si512();
    const __m512i one = _mm512_set1_epi32(1), two = _mm512_set1_epi32(2);
    // Window rows 0-1 as one 32-entry table (index bit 4: row 1), rows 2-3 as another; bit 1 of
    // the window row picks the table.
    const auto fetch = [&](__m512i lx, __m512i ly) {
      const __m512i idx = _mm512_or_si512(lx, _mm512_maskz_slli_epi32(all, _mm512_and_si512(ly, one), 4));
      const __m512i lo = _mm512_maskz_permutex2var_epi32(all, R[0], idx, R[1]);
      const __m512i hi = _mm512_maskz_permutex2var_epi32(all, R[2], idx, R[3]);
      return out(_mm512_mask_blend_epi32(_mm512_test_epi32_mask(ly, two), lo, hi));
    };
    p00 = fetch(lx0, ly0), p10 = fetch(lx1, ly0), p01 = fetch(lx0, ly1), p11 = fetch(lx1, ly1);
  }
  return true;
#else
  (void)base, (void)w, (void)h, (void)off, (void)x0, (void)x1, (void)y0, (void)y1;
  (void)p00, (void)p10, (void)p01, (void)p11;
  return false;
#endif
}

/// vwindow_bilinear<kNarrow>'s window, read from the texture's decoded planes
/// (Texture2D::unorm_planes(), TextureCube::unorm_planes()): t[c][k] is channel c of texel k (00,
/// 10, 01, 11) as byte / 255.0f, one float permute per texel and channel (narrow) or two and a
/// blend (wide), so nothing is decoded per lookup. Those are the values the packed texels decode
/// to (vunorm8), so nothing changes in the result. False (nothing written) where
/// vwindow_bilinear<kNarrow> is false.
template <int NC, bool kNarrow>
CGT_INLINE bool vwindow_planes(const float* planes, size_t plane_size, int w, int h, vi off, vi x0, vi x1, vi y0,
                               vi y1, vf (&t)[NC][4]) {
#if defined(__AVX512F__)
  constexpr int kCols = kNarrow ? 8 : 16;
  if (w < kCols || h < 4) [[unlikely]] return false;
  const __mmask16 all = 0xFFFF;
  alignas(64) int32_t o[kW], a0[kW], a1[kW], b0[kW], b1[kW];
  off.copy_to(o, stdx::vector_aligned);
  if (_mm512_cmpneq_epi32_mask(_mm512_load_si512(o), _mm512_set1_epi32(o[0])) != 0) [[unlikely]] return false;  // another face
  x0.copy_to(a0, stdx::vector_aligned), x1.copy_to(a1, stdx::vector_aligned);
  y0.copy_to(b0, stdx::vector_aligned), y1.copy_to(b1, stdx::vector_aligned);
  // Unlike vwindow_bilinear's, the window's rows are moved inside the level too (h >= 4), as its
  // columns are: it then holds every lane that the window at lane 0's row minus one holds, and
  // its rows are loaded without a check.
  const int xb = std::clamp(a0[0] - (kCols / 2 - 1), 0, w - kCols), yb = std::clamp(b0[0] - 1, 0, h - 4);
  const __m512i vxb = _mm512_set1_epi32(xb), vyb = _mm512_set1_epi32(yb);
  const __m512i lx0 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(a0), vxb);
  const __m512i lx1 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(a1), vxb);
  const __m512i ly0 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(b0), vyb);
  const __m512i ly1 = _mm512_maskz_sub_epi32(all, _mm512_load_si512(b1), vyb);
  if (_mm512_test_epi32_mask(_mm512_or_si512(lx0, lx1), _mm512_set1_epi32(~(kCols - 1))) != 0 ||
      _mm512_test_epi32_mask(_mm512_or_si512(ly0, ly1), _mm512_set1_epi32(~3)) != 0)
    [[unlikely]] return false;
  const float* const row0 = planes + o[0] + xb + static_cast<ptrdiff_t>(yb) * w;  // channel 0
  const auto row = [&](int c, int k) { return row0 + static_cast<ptrdiff_t>(c) * plane_size + k * w; };
  const auto put = [&](int c, int k, __m512 v) { t[c][k] = as_vf(v); };
  if constexpr (kNarrow) {
    // Window row k is entries 8k … 8k + 7 of the table (T01: rows 0-1, T23: rows 2-3).
    const __m512i r0 = _mm512_maskz_slli_epi32(all, ly0, 3), r1 = _mm512_maskz_slli_epi32(all, ly1, 3);
    const __m512i idx[4] = {_mm512_or_si512(lx0, r0), _mm512_or_si512(lx1, r0), _mm512_or_si512(lx0, r1),
                            _mm512_or_si512(lx1, r1)};
    for (int c = 0; c < NC; ++c) {
      const auto row8 = [&](int k) { return _mm256_loadu_ps(row(c, k)); };
      const auto table = [&](int k) {  // rows k and k + 1 (masked forms: GCC 12 warns in the others)
        const __m512 lo = _mm512_maskz_insertf32x8(all, _mm512_setzero_ps(), row8(k), 0);
        return _mm512_maskz_insertf32x8(all, lo, row8(k + 1), 1);
      };
      const __m512 T01 = table(0), T23 = table(2);
      for (int k = 0; k < 4; ++k) put(c, k, _mm512_maskz_permutex2var_ps(all, T01, idx[k], T23));
    }
  } else {
    // Rows 0-1 and 2-3 as two 32-entry tables (index bit 4: the odd row); bit 1 of the window row
    // picks the table.
    const __m512i one = _mm512_set1_epi32(1), two = _mm512_set1_epi32(2);
    const __m512i r0 = _mm512_maskz_slli_epi32(all, _mm512_and_si512(ly0, one), 4);
    const __m512i r1 = _mm512_maskz_slli_epi32(all, _mm512_and_si512(ly1, one), 4);
    const __m512i idx[4] = {_mm512_or_si512(lx0, r0), _mm512_or_si512(lx1, r0), _mm512_or_si512(lx0, r1),
                            _mm512_or_si512(lx1, r1)};
    const __mmask16 hi0 = _mm512_test_epi32_mask(ly0, two), hi1 = _mm512_test_epi32_mask(ly1, two);
    const __mmask16 hi[4] = {hi0, hi0, hi1, hi1};
    for (int c = 0; c < NC; ++c) {
      __m512 R[4];
      for (int k = 0; k < 4; ++k) R[k] = _mm512_loadu_ps(row(c, k));
      for (int k = 0; k < 4; ++k)
        put(c, k, _mm512_mask_blend_ps(hi[k], _mm512_maskz_permutex2var_ps(all, R[0], idx[k], R[1]),
                                       _mm512_maskz_permutex2var_ps(all, R[2], idx[k], R[3])));
    }
  }
  return true;
#else
  (void)planes, (void)plane_size, (void)w, (void)h, (void)off, (void)x0, (void)x1, (void)y0, (void)y1, (void)t;
  return false;
#endif
}

/// Channel c of packed texels (r | g << 8 | b << 16 | a << 24) as its byte, and as byte / 255.0f.
/// With AVX-512 the quotient comes without a division, in one multiply and one fused
/// multiply-add: fma(x, hi, x * lo), 1/255 split into two floats (hi = 1/255 rounded to float, lo
/// the float nearest the rest 1/255 − hi). x * hi is exact inside the fma and x * lo is off by far
/// less than the distance of any x / 255 from a rounding midpoint (its binary digits repeat x's 8
/// bits, so it is never near one), so the one rounding gives the correctly rounded x / 255 for
/// every byte (the plain product x * hi does not, for 126 of them); SamplerFast's
/// EveryByteDecodesAsItsDivisionBy255 checks all 256. Two operations, where a 16-lane division
/// costs several times more, and a bilinear RGB8 lookup decodes 12 channels. (The earlier form,
/// q = x * hi corrected by q + (x − 255 q) * hi, is also exact and takes three.)
CGT_INLINE vi vbyte(vi p, int c) {
#if defined(__AVX512BW__)
  // Byte c of each dword, zero-extended: one in-lane byte shuffle instead of a shift and a mask.
  if (c == 1 || c == 2) {
    alignas(64) int32_t a[kW];
    p.copy_to(a, stdx::vector_aligned);
    // Control byte 4j + c for the low byte of dword j of each 128-bit lane, 0x80 (zero) above it.
    const auto k = [c](int j) { return static_cast<int32_t>(0x80808000u | static_cast<uint32_t>(4 * j + c)); };
    const __m512i idx = _mm512_set_epi32(k(3), k(2), k(1), k(0), k(3), k(2), k(1), k(0), k(3), k(2), k(1), k(0),
                                         k(3), k(2), k(1), k(0));
    _mm512_store_si512(a, _mm512_shuffle_epi8(_mm512_load_si512(a), idx));
    return vi(a, stdx::vector_aligned);
  }
#endif
  return (p >> (8 * c)) & 255;
}
CGT_INLINE vf vunorm8(vi p, int c) {
  const vf x = stdx::static_simd_cast<vf>(vbyte(p, c));
#if defined(__AVX512F__)
  alignas(64) float a[kW];
  x.copy_to(a, stdx::vector_aligned);
  constexpr float kHi = static_cast<float>(1.0 / 255.0);
  constexpr float kLo = static_cast<float>(1.0 / 255.0 - static_cast<double>(kHi));
  const __m512 vx = _mm512_load_ps(a);
  const __m512 hi = _mm512_set1_ps(kHi), lo = _mm512_set1_ps(kLo);
  _mm512_store_ps(a, _mm512_fmadd_ps(vx, hi, _mm512_mul_ps(vx, lo)));
  return vf(a, stdx::vector_aligned);
#else
  return x / 255.0f;
#endif
}

/// table[idx] per lane for a 64-byte aligned table of 16 int32 or float entries (0 <= idx < 16):
/// one permute with AVX-512, a gather otherwise.
template <class T>
CGT_INLINE auto vtable16(const T* table, vi idx) {
  static_assert(std::is_same_v<T, int32_t> || std::is_same_v<T, float>);
#if defined(__AVX512F__)
  const __m512i r = _mm512_maskz_permutexvar_epi32(0xFFFF, m512i(idx), _mm512_load_si512(table));
  if constexpr (std::is_same_v<T, float>) return as_vf(_mm512_castsi512_ps(r));
  else return as_vi(r);
#else
  return vgather(table, idx);
#endif
}

/// Each lane's face's level-0 offset in a cube's packed() texels (face 0 … 5): PackedLevels::face0.
CGT_INLINE vi vface_offsets(const PackedLevels& T, vi face) { return vtable16(T.face0, face); }

/// One level slot per lane: the level's size and offset. Broadcast when every lane has the same
/// slot (a 2D texture's usual case: one level for the 4 quads of a batch); when only the level is
/// the same (a cube's usual case: lanes on different faces of one size) only the offset is
/// gathered; everything is gathered otherwise.
struct SlotInfo {
  vi off, w, h;
  vf fw, fh, iw, ih;
  int w0 = 0, h0 = 0;  ///< every lane's level size, when it is one (else 0)
  /// TextureCube::unorm_planes() and its plane size, when the lookup may read them (else null).
  const float* planes = nullptr;
  size_t plane_size = 0;
  /// Lanes at per-lane offsets into levels of slot k's size.
  SlotInfo(const PackedLevels& T, vi offsets, int k)
      : off(offsets), w(T.w[k]), h(T.h[k]), fw(T.fw[k]), fh(T.fh[k]), iw(T.iw[k]), ih(T.ih[k]), w0(T.w[k]),
        h0(T.h[k]) {}
  /// Lanes at per-lane levels of a 2D texture (slots 0 … 15): permutes of the first 16 slots.
  explicit SlotInfo(const PackedLevels& T, vi level)
      : off(vtable16(T.off, level)), w(vtable16(T.w, level)), h(vtable16(T.h, level)), fw(vtable16(T.fw, level)),
        fh(vtable16(T.fh, level)), iw(vtable16(T.iw, level)), ih(vtable16(T.ih, level)) {}
  SlotInfo(const PackedLevels& T, const int32_t* slot, bool uniform_slot, bool uniform_size) {
    const int k = slot[0];
    if (uniform_size) w0 = T.w[k], h0 = T.h[k];
    if (uniform_slot) {
      off = T.off[k];
    } else {
      off = vgather(T.off, vi(slot, stdx::vector_aligned));
    }
    if (uniform_size) {
      w = T.w[k], h = T.h[k];
      fw = T.fw[k], fh = T.fh[k], iw = T.iw[k], ih = T.ih[k];
    } else {
      const vi sl(slot, stdx::vector_aligned);
      w = vgather(T.w, sl), h = vgather(T.h, sl);
      fw = vgather(T.fw, sl), fh = vgather(T.fh, sl), iw = vgather(T.iw, sl), ih = vgather(T.ih, sl);
    }
  }
};

/// The texel indices of a bilinear footprint (x0, x1 of u, y0, y1 of v: u = s * w - 0.5 and v =
/// t * h - 0.5) with AVX-512, floored straight to integers (one rounding conversion) and wrapped as
/// integers, so that the loads' addresses need not wait for the float floor; the same indices as
/// vwrap and vwrap_next on floor(u) and floor(v):
///   - CLAMP_TO_EDGE on coordinates in [0, 1] (kInUnit): u in [-0.5, w - 0.5], clamp(floor(u),
///     0, w - 1) and clamp(floor(u) + 1, 0, w - 1) in integers.
///   - REPEAT (power-of-two sizes): floor(u) & (w - 1), the value of the exact float wrap, where
///     every |floor(u)| < 2^31; false otherwise (the conversion then gives INT_MIN), and the
///     caller wraps in float.
/// False, with nothing written, for other wraps and without AVX-512.
template <Wrap WS, Wrap WT, bool kInUnit, class Slot>
CGT_INLINE bool int_wraps(vf u, vf v, const Slot& L, vi& x0, vi& y0, vi& x1, vi& y1) {
#if defined(__AVX512F__)
  constexpr bool kClamp = kInUnit && WS == Wrap::ClampToEdge && WT == Wrap::ClampToEdge;
  constexpr bool kRepeat = WS == Wrap::Repeat && WT == Wrap::Repeat;
  if constexpr (kClamp || kRepeat) {
    const __mmask16 all = 0xFFFF;
    constexpr int kDown = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;
    const __m512i iu = _mm512_maskz_cvt_roundps_epi32(all, m512(u), kDown);
    const __m512i iv = _mm512_maskz_cvt_roundps_epi32(all, m512(v), kDown);
    const __m512i one = _mm512_set1_epi32(1);
    const __m512i wm = _mm512_maskz_sub_epi32(all, m512i(L.w), one), hm = _mm512_maskz_sub_epi32(all, m512i(L.h), one);
    const __m512i iu1 = _mm512_maskz_add_epi32(all, iu, one), iv1 = _mm512_maskz_add_epi32(all, iv, one);
    if constexpr (kClamp) {
      const __m512i zero = _mm512_setzero_si512();
      const auto clamp = [&](__m512i i, __m512i hi) {
        return _mm512_maskz_min_epi32(all, _mm512_maskz_max_epi32(all, i, zero), hi);
      };
      x0 = as_vi(clamp(iu, wm)), x1 = as_vi(clamp(iu1, wm));
      y0 = as_vi(clamp(iv, hm)), y1 = as_vi(clamp(iv1, hm));
    } else {
      const __m512i out_of_range = _mm512_set1_epi32(INT32_MIN);
      if ((_mm512_cmpeq_epi32_mask(iu, out_of_range) | _mm512_cmpeq_epi32_mask(iv, out_of_range)) != 0)
        [[unlikely]] return false;
      x0 = as_vi(_mm512_maskz_and_epi32(all, iu, wm)), x1 = as_vi(_mm512_maskz_and_epi32(all, iu1, wm));
      y0 = as_vi(_mm512_maskz_and_epi32(all, iv, hm)), y1 = as_vi(_mm512_maskz_and_epi32(all, iv1, hm));
    }
    return true;
  }
#endif
  (void)u, (void)v, (void)L, (void)x0, (void)y0, (void)x1, (void)y1;
  return false;
}

/// Per-level accumulator: float values (Exact) or 8.16 fixed-point codes (Hardware).
template <bool kHw> using FastAcc = std::conditional_t<kHw, vu, vf>;

/// One level per lane, LINEAR or NEAREST for all 16 lanes; r[c] for c < NC. kInUnit: the
/// coordinates are known to lie in [0, 1] (a cube face's, from vselect_face), where sanitize()
/// changes nothing.
template <int NC, bool kHw, Wrap WS, Wrap WT, bool kLin, bool kInUnit = false>
CGT_INLINE void fast_pass(const int32_t* tex, const SlotInfo& L, vf s, vf t, FastAcc<kHw> (&r)[4]) {
  if constexpr (!kInUnit) {
    s = vsanitize(s);
    t = vsanitize(t);
  }
  if constexpr (kLin) {
    const vf u = s * L.fw - 0.5f, v = t * L.fh - 0.5f;
    const vf fu = vfloor(u), fv = vfloor(v);
    const vf a = u - fu, b = v - fv;
    vi x0, y0, x1, y1;
    if (!int_wraps<WS, WT, kInUnit>(u, v, L, x0, y0, x1, y1)) {
      x0 = vwrap<WS>(fu, L.fw, L.iw), y0 = vwrap<WT>(fv, L.fh, L.ih);
      x1 = vwrap_next<WS>(fu, x0, L.w, L.fw), y1 = vwrap_next<WT>(fv, y0, L.h, L.fh);
    }
    vf w00 = 0.0f, w10 = 0.0f, w01 = 0.0f, w11 = 0.0f;  // Exact: the bilinear weights
    if constexpr (!kHw) w00 = (1.0f - a) * (1.0f - b), w10 = a * (1.0f - b), w01 = (1.0f - a) * b, w11 = a * b;
    bool window = true;  // whether to try a window of packed texels
    if constexpr (!kHw) {
      if (L.planes != nullptr) {  // RGB8 with decoded planes (channel 3: byte 255, 1.0f)
        vf tx[3][4];
        if (vwindow_planes<3, kInUnit>(L.planes, L.plane_size, L.w0, L.h0, L.off, x0, x1, y0, y1, tx)) [[likely]] {
          for (int c = 0; c < NC; ++c)
            r[c] = c < 3 ? w00 * tx[c][0] + w10 * tx[c][1] + w01 * tx[c][2] + w11 * tx[c][3] : w00 + w10 + w01 + w11;
          return;
        }
        window = false;  // the packed window is the same window
      }
    }
    vi p00, p10, p01, p11;
    // The narrow window for cube faces (kInUnit).
    if (!(window && vwindow_bilinear<kInUnit>(tex, L.w0, L.h0, L.off, x0, x1, y0, y1, p00, p10, p01, p11)))
      vgather_bilinear(tex, L.off + y0 * L.w, L.off + y1 * L.w, x0, x1, p00, p10, p01, p11);
    if constexpr (kHw) {
      const vu a1 = stdx::static_simd_cast<vu>(stdx::static_simd_cast<vi>(a * 256.0f + 0.5f));
      const vu b1 = stdx::static_simd_cast<vu>(stdx::static_simd_cast<vi>(b * 256.0f + 0.5f));
      const vu a0 = 256u - a1, b0 = 256u - b1;
      for (int c = 0; c < NC; ++c) {
        const vu lo = stdx::static_simd_cast<vu>(vbyte(p00, c)) * a0 + stdx::static_simd_cast<vu>(vbyte(p10, c)) * a1;
        const vu hi = stdx::static_simd_cast<vu>(vbyte(p01, c)) * a0 + stdx::static_simd_cast<vu>(vbyte(p11, c)) * a1;
        r[c] = lo * b0 + hi * b1;
      }
    } else {
      for (int c = 0; c < NC; ++c)
        r[c] = w00 * vunorm8(p00, c) + w10 * vunorm8(p10, c) + w01 * vunorm8(p01, c) + w11 * vunorm8(p11, c);
    }
  } else {
    const vi x = vwrap<WS>(vfloor(s * L.fw), L.fw, L.iw);
    const vi y = vwrap<WT>(vfloor(t * L.fh), L.fh, L.ih);
    const vi p = vgather(tex, L.off + y * L.w + x);
    for (int c = 0; c < NC; ++c) {
      if constexpr (kHw) r[c] = stdx::static_simd_cast<vu>(vbyte(p, c)) << 16;
      else r[c] = vunorm8(p, c);
    }
  }
}

#if defined(__AVX512F__)
/// Each of 16 lanes' quad differences (lanes 4q … 4q + 3 are quad q's pixels 00, 10, 01, 11) in
/// texel units of a w0 x h0 level: d = {(s1 - s0) * w0, (t1 - t0) * h0, (s2 - s0) * w0, (t2 - t0) *
/// h0}, as lane_lambdas computes them; each lane's quad's pixels 0, 1 and 2 by permutes.
CGT_INLINE void quad_differences512(__m512 vs, __m512 vt, float w0, float h0, __m512 (&d)[4]) {
  const __mmask16 all = 0xFFFF;
  const __m512i i0 = _mm512_set_epi32(12, 12, 12, 12, 8, 8, 8, 8, 4, 4, 4, 4, 0, 0, 0, 0);
  const __m512i i1 = _mm512_maskz_add_epi32(all, i0, _mm512_set1_epi32(1));
  const __m512i i2 = _mm512_maskz_add_epi32(all, i0, _mm512_set1_epi32(2));
  const __m512 s0 = _mm512_maskz_permutexvar_ps(all, i0, vs), t0 = _mm512_maskz_permutexvar_ps(all, i0, vt);
  const __m512 vw = _mm512_set1_ps(w0), vh = _mm512_set1_ps(h0);
  d[0] = _mm512_mul_ps(_mm512_sub_ps(_mm512_maskz_permutexvar_ps(all, i1, vs), s0), vw);
  d[1] = _mm512_mul_ps(_mm512_sub_ps(_mm512_maskz_permutexvar_ps(all, i1, vt), t0), vh);
  d[2] = _mm512_mul_ps(_mm512_sub_ps(_mm512_maskz_permutexvar_ps(all, i2, vs), s0), vw);
  d[3] = _mm512_mul_ps(_mm512_sub_ps(_mm512_maskz_permutexvar_ps(all, i2, vt), t0), vh);
}
#endif

/// quad_differences512 on simd vectors (a plain loop without AVX-512).
CGT_INLINE void quad_differences(vf s, vf t, float w0, float h0, vf& dudx, vf& dvdx, vf& dudy, vf& dvdy) {
  alignas(64) float a[kW], b[kW];
  s.copy_to(a, stdx::vector_aligned);
  t.copy_to(b, stdx::vector_aligned);
#if defined(__AVX512F__)
  __m512 d[4];
  quad_differences512(_mm512_load_ps(a), _mm512_load_ps(b), w0, h0, d);
  alignas(64) float r[4][kW];
  for (int k = 0; k < 4; ++k) _mm512_store_ps(r[k], d[k]);
  dudx = vf(r[0], stdx::vector_aligned), dvdx = vf(r[1], stdx::vector_aligned);
  dudy = vf(r[2], stdx::vector_aligned), dvdy = vf(r[3], stdx::vector_aligned);
#else
  alignas(64) float p[6][kW];
  for (int i = 0; i < kW; ++i) {
    const int q = i & ~3;
    p[0][i] = a[q], p[1][i] = b[q], p[2][i] = a[q + 1], p[3][i] = b[q + 1], p[4][i] = a[q + 2], p[5][i] = b[q + 2];
  }
  const auto v = [&](int k) { return vf(p[k], stdx::vector_aligned); };
  dudx = (v(2) - v(0)) * w0, dvdx = (v(3) - v(1)) * h0, dudy = (v(4) - v(0)) * w0, dvdy = (v(5) - v(1)) * h0;
#endif
}

/// Whether every one of 16 lanes is magnified, from its quad's differences in texel units: no lane
/// with X = dudx² + dvdx² not NaN and X or Y = dudy² + dvdy² above 1 + 2^-23 (quads_magnified
/// says why that is rho <= 1 or NaN).
CGT_INLINE bool differences_magnified(vf dudx, vf dvdx, vf dudy, vf dvdy) {
  const vf x = dudx * dudx + dvdx * dvdx, y = dudy * dudy + dvdy * dvdy;
  const vf edge = 0x1.000002p0f;  // 1 + 2^-23
  return stdx::none_of((x == x) && (x > edge || y > edge));
}

/// Whether quad_lambda without a bias gives 0 for each of the 4 quads of 16 lanes (rho <= 1 or
/// NaN: magnified), from its differences 16 lanes at once (each lane its quad's). Without the
/// square roots: for a float X >= 0, sqrt(X) > 1 exactly when X > 1 + 2^-23 (sqrt(1 + 2^-23)
/// rounds to 1, sqrt(1 + 2^-22) to 1 + 2^-23), so with rx = sqrt(X), ry = sqrt(Y) and
/// rho = std::max(rx, ry) (rx when rx is NaN or ry is), rho > 1 exactly when X is not NaN and
/// X > 1 + 2^-23 or Y > 1 + 2^-23. Without AVX-512 the same from quad_differences (simd).
CGT_INLINE bool quads_magnified(const float* s, const float* t, float w0, float h0) {
#if defined(__AVX512F__)
  __m512 d[4];
  quad_differences512(_mm512_loadu_ps(s), _mm512_loadu_ps(t), w0, h0, d);
  const __m512 dudx = d[0], dvdx = d[1], dudy = d[2], dvdy = d[3];
  const __m512 x = _mm512_add_ps(_mm512_mul_ps(dudx, dudx), _mm512_mul_ps(dvdx, dvdx));
  const __m512 y = _mm512_add_ps(_mm512_mul_ps(dudy, dudy), _mm512_mul_ps(dvdy, dvdy));
  const __m512 edge = _mm512_set1_ps(0x1.000002p0f);  // 1 + 2^-23
  const __mmask16 minified = static_cast<__mmask16>(
      _mm512_cmp_ps_mask(x, x, _CMP_ORD_Q) &
      (_mm512_cmp_ps_mask(x, edge, _CMP_GT_OQ) | _mm512_cmp_ps_mask(y, edge, _CMP_GT_OQ)));
  return minified == 0;
#else
  vf dudx, dvdx, dudy, dvdy;
  quad_differences(vload(s), vload(t), w0, h0, dudx, dvdx, dudy, dvdy);
  return differences_magnified(dudx, dvdx, dudy, dvdy);
#endif
}

/// quads_magnified for 16 lanes that are single pixels: each lane's quad differences (coordinate
/// units, LaneDerivatives) instead of its quad's lanes; the same operations on the same values.
CGT_INLINE bool lanes_magnified(vf dsdx, vf dtdx, vf dsdy, vf dtdy, float w0, float h0) {
  return differences_magnified(dsdx * w0, dtdx * h0, dsdy * w0, dtdy * h0);
}

/// quad_lambda (textures/sampler.cpp) for 16 lanes from their differences in texel units of level
/// 0 (each lane its quad's): the same products and sums in the same order, rho = std::max(rx, ry)
/// of the correctly rounded square roots rx = sqrt(X), ry = sqrt(Y), and lod_log2; 0 where there
/// is no bias and rho <= 1 or NaN (magnified). One square root: rho is sqrt(X < Y ? Y : X), since
/// a correctly rounded sqrt never decreases (X < Y gives rx <= ry, and rx == ry is the same
/// value), std::max(rx, ry) is rx < ry ? ry : rx, and a NaN X (or Y) gives rx (NaN or sqrt(X))
/// either way.
CGT_INLINE vf lane_lambda16(vf dudx, vf dvdx, vf dudy, vf dvdy, float bias) {
  const vf x = dudx * dudx + dvdx * dvdx, y = dudy * dudy + dvdy * dvdy;
  vf m = x;
  where(x < y, m) = y;
  const vf rho = vsqrt(m);
  alignas(64) float r[kW], l[kW];
  rho.copy_to(r, stdx::vector_aligned);
  lod_log2_16(r, l);
  vf lam = vf(l, stdx::vector_aligned) + bias;
  if (bias == 0.0f) where(!(rho > 1.0f), lam) = 0.0f;
  return lam;
}

/// select_face on 16 lanes: the same comparisons and operations per lane, without branches.
/// face_index the face, fs and ft the face coordinates. With AVX-512 in intrinsics (the selections
/// as mask blends, the face number in integers), the same operations as the simd form below.
CGT_INLINE void vselect_face(vf x, vf y, vf z, vi& face_index, vf& fs, vf& ft) {
#if defined(__AVX512F__)
  const __mmask16 all = 0xFFFF;
  const __m512 X = m512(x), Y = m512(y), Z = m512(z);
  const __m512 sign = _mm512_set1_ps(-0.0f);
  const __mmask16 nan = _mm512_cmp_ps_mask(X, X, _CMP_UNORD_Q) | _mm512_cmp_ps_mask(Y, Y, _CMP_UNORD_Q) |
                        _mm512_cmp_ps_mask(Z, Z, _CMP_UNORD_Q);
  const __m512 ax = _mm512_maskz_andnot_ps(all, sign, X), ay = _mm512_maskz_andnot_ps(all, sign, Y),
               az = _mm512_maskz_andnot_ps(all, sign, Z);
  const __mmask16 zs = _mm512_cmp_ps_mask(az, ax, _CMP_GE_OQ) & _mm512_cmp_ps_mask(az, ay, _CMP_GE_OQ);
  const __mmask16 ys = static_cast<__mmask16>(~zs & _mm512_cmp_ps_mask(ay, ax, _CMP_GE_OQ));
  const __mmask16 xs = static_cast<__mmask16>(~zs & ~ys);
  const __m512 m = _mm512_mask_blend_ps(zs, _mm512_mask_blend_ps(ys, X, Y), Z);
  const __m512 ma = _mm512_maskz_max_ps(all, _mm512_maskz_max_ps(all, ax, ay), az);
  const __mmask16 neg = static_cast<__mmask16>(~_mm512_cmp_ps_mask(m, _mm512_setzero_ps(), _CMP_GE_OQ));
  __m512i face = _mm512_maskz_mov_epi32(ys, _mm512_set1_epi32(2));
  face = _mm512_mask_mov_epi32(face, zs, _mm512_set1_epi32(4));
  face = _mm512_mask_add_epi32(face, neg, face, _mm512_set1_epi32(1));
  __m512 sc = _mm512_mask_blend_ps(xs, X, Z);
  sc = _mm512_mask_xor_ps(sc, static_cast<__mmask16>((xs & ~neg) | (zs & neg)), sc, sign);
  __m512 tc = _mm512_maskz_xor_ps(all, Y, sign);
  tc = _mm512_mask_blend_ps(ys, tc, Z);
  tc = _mm512_mask_xor_ps(tc, static_cast<__mmask16>(ys & neg), tc, sign);
  const __m512 half = _mm512_set1_ps(0.5f), one = _mm512_set1_ps(1.0f);
  __m512 s = _mm512_maskz_mul_ps(all, half, _mm512_maskz_add_ps(all, _mm512_maskz_div_ps(all, sc, ma), one));
  __m512 t = _mm512_maskz_mul_ps(all, half, _mm512_maskz_add_ps(all, _mm512_maskz_div_ps(all, tc, ma), one));
  const __mmask16 centre = nan | _mm512_cmp_ps_mask(ma, _mm512_setzero_ps(), _CMP_EQ_OQ);
  s = _mm512_mask_mov_ps(s, centre | _mm512_cmp_ps_mask(s, s, _CMP_UNORD_Q), half);
  t = _mm512_mask_mov_ps(t, centre | _mm512_cmp_ps_mask(t, t, _CMP_UNORD_Q), half);
  face = _mm512_mask_mov_epi32(face, centre, _mm512_set1_epi32(4));
  face_index = as_vi(face);
  fs = as_vf(s), ft = as_vf(t);
#else
  const auto nan = !(x == x) || !(y == y) || !(z == z);
  const vf ax = stdx::abs(x), ay = stdx::abs(y), az = stdx::abs(z);
  const auto zs = az >= ax && az >= ay;
  const auto ys = !zs && ay >= ax;
  const auto xs = !zs && !ys;
  // The major axis' coordinate m (x, y or z), ma = |m|, and its side: neg is !(m >= 0), so −0 is
  // positive and NaN negative, as in select_face (NaN lanes then take the centre below). Then:
  //   X: face 0 / 1, sc = −z / z, tc = −y;  Y: face 2 / 3, sc = x, tc = z / −z;
  //   Z: face 4 / 5, sc = x / −x, tc = −y   (for m >= 0 / m < 0; a negation is a sign flip).
  vf m = x;
  where(ys, m) = y;
  where(zs, m) = z;
  // |m| is the largest of |x|, |y| and |z|, whichever axis the ties pick (a NaN lane takes the
  // centre below, whatever ma is): two max operations that need not wait for the choice.
  const vf ma = stdx::max(stdx::max(ax, ay), az);
  const auto neg = !(m >= 0.0f);
  vf face = 0.0f;
  where(ys, face) = 2.0f;
  where(zs, face) = 4.0f;
  where(neg, face) += 1.0f;
  vf sc = x;
  where(xs, sc) = z;
  where((xs && !neg) || (zs && neg), sc) = -sc;
  vf tc = -y;
  where(ys, tc) = z;
  where(ys && neg, tc) = -tc;
  fs = 0.5f * (sc / ma + 1.0f), ft = 0.5f * (tc / ma + 1.0f);
  where(!(fs == fs), fs) = 0.5f;
  where(!(ft == ft), ft) = 0.5f;
  const auto centre = nan || ma == 0.0f;
  where(centre, face) = 4.0f;
  where(centre, fs) = 0.5f;
  where(centre, ft) = 0.5f;
  face_index = stdx::static_simd_cast<vi>(face);
#endif
}

/// Add n lookups and their texel fetches to this thread's counters of the unit (pipeline/counters.h).
CGT_INLINE void count(int unit, int n, uint64_t texels) {
  if (unit < 0 || unit >= cgp::TextureCounters::kUnits) return;
  auto& ctr = cgp::thread_texture_counters();
  ctr.calls[unit] += static_cast<uint64_t>(n);
  ctr.texels[unit] += texels;
}

CGT_INLINE bool quads_magnified(vf s, vf t, float w0, float h0) {
  alignas(64) float a[kW], b[kW];
  s.copy_to(a, stdx::vector_aligned);
  t.copy_to(b, stdx::vector_aligned);
  return quads_magnified(a, b, w0, h0);
}

/// NormalizeMethod::Math with MathNormalize::Float on 16 lanes, range-compressed: rgba =
/// (0.5 n + 0.5, 1) with n = v * (1 / sqrt(dot(v, v))), the zero vector giving n = 0.
CGT_INLINE void math_normalize16(vf x, vf y, vf z, vf (&rgba)[4]) {
  const vf d = x * x + y * y + z * z;
  const vf inv = 1.0f / vsqrt(d);
  vf nx = x * inv, ny = y * inv, nz = z * inv;
  const auto zero = d == 0.0f;
  if (stdx::any_of(zero)) [[unlikely]] {  // (the usual batch has no zero vector)
    where(zero, nx) = 0.0f;
    where(zero, ny) = 0.0f;
    where(zero, nz) = 0.0f;
  }
  rgba[0] = 0.5f * nx + 0.5f;
  rgba[1] = 0.5f * ny + 0.5f;
  rgba[2] = 0.5f * nz + 0.5f;
  rgba[3] = 1.0f;
}

/// One bilinear lookup of 16 lanes in info's level with both wraps REPEAT (power-of-two sizes) or
/// both CLAMP_TO_EDGE, in exact precision: fast_pass's linear case, RGB8 alpha 1.
template <bool kInUnit>
CGT_INLINE void bilinear_level(const int32_t* tex, const SlotInfo& info, bool repeat, bool rgba8, vf s, vf t,
                               vf (&rgba)[4]) {
  constexpr Wrap R = Wrap::Repeat, C = Wrap::ClampToEdge;
  if (repeat) fast_pass<4, false, R, R, true, kInUnit>(tex, info, s, t, rgba);
  else fast_pass<4, false, C, C, true, kInUnit>(tex, info, s, t, rgba);
  if (!rgba8) rgba[3] = 1.0f;
}

// ---- inline entry points (programs/cg.h) ------------------------------------------------------
//
// tex2D and texCUBE on one batch of 16 lanes (4 whole quads) for the cases the Chapter 8 scenes
// spend their time in, so that a fragment program's batch loop (flattened in pipeline/raster.h)
// holds the lookup itself: no call, no spill of the program's live vectors around it, no copy of
// the coordinates and results through memory. Each takes exactly the path, and so gives exactly
// the bits and the counts, that sample2D / sampleCube take for the same 16 lanes; the tests check
// that. False, with nothing done, for every other case: the caller then calls sample2D /
// sampleCube.

/// sample2D_inline's lookup where some lane is minified, for LINEAR_MIPMAP_LINEAR without a bias
/// (the Chapter 8 normal map, partly minified in the torus): each lane's lambda, its levels as
/// FastLanes::choose_lanes chooses them (d1 = floor(lambda), d2 = d1 + 1 and frac = lambda − d1
/// for 0 < lambda < q; level q alone from lambda q on; level 0 alone where lambda is 0:
/// magnified), two bilinear lookups and the blend (1 − frac) * A + frac * B where there are two
/// levels: the operations sample2D's fast path performs for the same lanes. When every lane has
/// the same first level, both lookups are at one level each (broadcast sizes, the windows of
/// rows); otherwise every lane's level sizes and offsets come from permutes of the first 16 slots.
/// False, with nothing done, for other sampler states.
CGT_INLINE bool sample2D_minified(const Sampler2D& sp, const PackedLevels& T, bool repeat, vf s, vf t,
                                  const LaneDerivatives* d, vf (&rgba)[4]) {
  const Texture2D* tex = sp.texture;
  const SamplerState& st = sp.state;
  const int q = std::min(tex->levels(), kMaxLevels) - 1;
  if (st.lod_bias != 0.0f || st.min_filter != Filter::LinearMipmapLinear || q < 1) return false;
  const float w0 = T.fw[0], h0 = T.fh[0];
  vf dudx, dvdx, dudy, dvdy;
  if (d != nullptr) {
    dudx = vload(d->dsdx) * w0, dvdx = vload(d->dtdx) * h0, dudy = vload(d->dsdy) * w0, dvdy = vload(d->dtdy) * h0;
  } else {
    quad_differences(s, t, w0, h0, dudx, dvdx, dudy, dvdy);
  }
  const vf lam = lane_lambda16(dudx, dvdx, dudy, dvdy, 0.0f);  // >= 0, not NaN (magnified: 0)
  const auto* texels = reinterpret_cast<const int32_t*>(tex->packed().data());
  const bool rgba8 = tex->format() == Format::RGBA8;
  const auto at_level = [&](int k) {  // every lane at level k
    SlotInfo info(T, vi(T.off[k]), k);
    if (!tex->unorm_planes().empty()) info.planes = tex->unorm_planes().data(), info.plane_size = tex->packed().size();
    return info;
  };
  const auto blend = [&](auto two, vf frac, const vf(&b)[4]) {
    for (int c = 0; c < (rgba8 ? 4 : 3); ++c) where(two, rgba[c]) = (1.0f - frac) * rgba[c] + frac * b[c];  // RGB8: alpha 1
    count(sp.unit, kW, 4 * kW + 4 * static_cast<uint64_t>(stdx::popcount(two)));
  };
  vf b[4];
  if (stdx::none_of(lam >= 1.0f)) [[likely]] {
    // Levels 0 and 1 (d1 = 0, frac = lambda where lambda > 0), looked up without waiting for
    // lambda: the usual partly minified batch.
    bilinear_level<false>(texels, at_level(0), repeat, rgba8, s, t, rgba);
    bilinear_level<false>(texels, at_level(1), repeat, rgba8, s, t, b);
    blend(lam > 0.0f, lam, b);
    return true;
  }
  // choose_lanes: lc = min(lambda, 64); floor(lc) as a truncation (lc >= 0), exact.
  vf lc = lam;
  where(vf(64.0f) < lc, lc) = 64.0f;
  const vf fl = stdx::static_simd_cast<vf>(stdx::static_simd_cast<vi>(lc));
  const vf fq = static_cast<float>(q);
  const auto two = lam > 0.0f && lc < fq;
  vf d1 = fl;
  where(!(lc < fq), d1) = fq;
  const vi level1 = stdx::static_simd_cast<vi>(d1);
  vi level2 = level1 + 1;
  where(level2 > q, level2) = q;
  const bool any_two = stdx::any_of(two);
  const int k1 = level1[0];
  if (stdx::all_of(level1 == k1)) {
    bilinear_level<false>(texels, at_level(k1), repeat, rgba8, s, t, rgba);
    if (any_two) bilinear_level<false>(texels, at_level(std::min(k1 + 1, q)), repeat, rgba8, s, t, b);
  } else {
    bilinear_level<false>(texels, SlotInfo(T, level1), repeat, rgba8, s, t, rgba);
    if (any_two) bilinear_level<false>(texels, SlotInfo(T, level2), repeat, rgba8, s, t, b);
  }
  blend(two, lc - fl, b);
  return true;
}

/// tex2D: RGB8 / RGBA8, exact precision, LINEAR magnification, wraps REPEAT (power-of-two sizes)
/// or CLAMP_TO_EDGE on both axes, and the 4 quads magnified (or no level of detail at all): the
/// bilinear level-0 lookup. With d, the 16 lanes are single pixels, each magnified by its own
/// quad's differences (sample2D with LaneDerivatives). Where some lane is minified,
/// sample2D_minified answers or declines.
CGT_INLINE bool sample2D_inline(const Sampler2D& sp, vf s, vf t, const LaneDerivatives* d, vf (&rgba)[4]) {
  const Texture2D* tex = sp.texture;
  const SamplerState& st = sp.state;
  if (tex == nullptr || tex->levels() == 0 || st.precision != Precision::Exact || st.srgb ||
      !filter_is_linear(st.mag_filter))
    [[unlikely]] return false;
  const std::vector<uint32_t>& packed = tex->packed();  // empty unless RGB8 / RGBA8
  if (packed.empty()) [[unlikely]] return false;
  const PackedLevels& T = tex->packed_levels();
  const bool repeat = st.wrap_s == Wrap::Repeat && st.wrap_t == Wrap::Repeat;
  if (!(repeat && T.pow2) && !(st.wrap_s == Wrap::ClampToEdge && st.wrap_t == Wrap::ClampToEdge)) return false;
  if (needs_lod(st, std::min(tex->levels(), kMaxLevels)) &&
      !(st.lod_bias == 0.0f &&
        (d == nullptr ? quads_magnified(s, t, T.fw[0], T.fh[0])
                      : lanes_magnified(vload(d->dsdx), vload(d->dtdx), vload(d->dsdy), vload(d->dtdy), T.fw[0], T.fh[0]))))
    [[unlikely]] return sample2D_minified(sp, T, repeat, s, t, d, rgba);
  SlotInfo level0(T, vi(T.off[0]), 0);
  if (!tex->unorm_planes().empty()) level0.planes = tex->unorm_planes().data(), level0.plane_size = packed.size();
  bilinear_level<false>(reinterpret_cast<const int32_t*>(packed.data()), level0, repeat,
                        tex->format() == Format::RGBA8, s, t, rgba);
  count(sp.unit, kW, 4 * kW);
  return true;
}

/// texCUBE: math normalize in float (NormalizeMethod::Math, MathNormalize::Float), or a cube
/// texture in RGB8 / RGBA8, exact precision, not seamless, LINEAR magnification, CLAMP_TO_EDGE,
/// without level of detail (one level, or no mip selection and LINEAR minification too), no
/// renormalize: the normalization cube map's lookup.
CGT_INLINE bool sampleCube_inline(const SamplerCube& sp, vf x, vf y, vf z, vf (&rgba)[4]) {
  if (sp.method == NormalizeMethod::Math && sp.math == 0) {
    math_normalize16(x, y, z, rgba);
    count(sp.unit, kW, 0);
    return true;
  }
  const TextureCube* cube = sp.texture;
  const SamplerState& st = sp.state;
  if (sp.method != NormalizeMethod::CubeMap || cube == nullptr || sp.renormalize || st.seamless ||
      st.precision != Precision::Exact || st.srgb || !filter_is_linear(st.mag_filter) ||
      st.wrap_s != Wrap::ClampToEdge || st.wrap_t != Wrap::ClampToEdge)
    [[unlikely]] return false;
  const std::vector<uint32_t>& packed = cube->packed();  // empty unless every face is RGB8 / RGBA8
  const int levels = cube->face(0).levels();
  if (levels == 0 || packed.empty() || needs_lod(st, std::min(levels, kMaxLevels))) [[unlikely]] return false;
  const PackedLevels& T = cube->packed_levels();
  vi face;
  vf s, t;
  vselect_face(x, y, z, face, s, t);
  SlotInfo info(T, vface_offsets(T, face), 0);
  if (!cube->unorm_planes().empty()) info.planes = cube->unorm_planes().data(), info.plane_size = packed.size();
  // vselect_face's s and t lie in [0, 1]: |sc|, |tc| <= |ma|, and NaN, 0 and inf/inf give 0.5.
  bilinear_level<true>(reinterpret_cast<const int32_t*>(packed.data()), info, false, cube->format() == Format::RGBA8,
                       s, t, rgba);
  count(sp.unit, kW, 4 * kW);
  return true;
}

}  // namespace tex::fast
