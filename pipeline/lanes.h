// Lane types: how many fragments (or vertices) a program body processes at once.
//
// A Cg program is written once, as a template over a lane type L, and instantiated for
//   - float              one value: vertex programs, single-point evaluation (tests, `cgpipe sample`);
//   - ScalarLanes<N>     N values held in a plain array, every operation a scalar loop: the exact
//                        reference the SIMD path is tested against;
//   - SimdLanes<N>       N values in one std::experimental::simd register group: the fast path.
// Fragment lanes come in whole 2x2 quads (N % 4 == 0); lane i of a batch is pixel
// (quad q = i/4, x = i&1, y = (i>>1)&1), so ddx/ddy and texture LOD read neighbours inside a quad.
// The one exception is a batch of single pixels (PixelLanes below), which the pipeline builds only
// for programs that declare they need no neighbour but the one it provides.
//
// Both lane kinds perform the same IEEE-754 single-precision operations in the same order (the
// build disables FMA contraction), so their results are bit-identical; tests/pipeline checks it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <experimental/simd>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <type_traits>

// clang with libstdc++'s <experimental/simd> mishandles the AVX-512 mask ABI: with clang 14 and
// libstdc++ 12, where(mask, v) = x on 16-lane masks leaves v unchanged at -O2 as at -O0 (a select
// returned the wrong operand; newer pairs stop at a static_assert in simd_x86.h). Every g++ build
// is correct; CMakeLists.txt builds clang without AVX-512 (-mno-avx512f).
#if defined(__clang__) && defined(__AVX512F__)
#error "cgpipe: clang with AVX-512 miscompiles std::experimental::simd masks; add -mno-avx512f or use g++"
#endif

namespace cg {

namespace stdx = std::experimental;

#if defined(__AVX512F__)
/// 16 lanes of float or int32 as one AVX-512 register, and back: memcpy, which GCC keeps in
/// registers. For the intrinsics beside simd code (here and in textures/sampler_fast.h).
namespace simd512 {
using vf16 = stdx::fixed_size_simd<float, 16>;
using vi16 = stdx::fixed_size_simd<int32_t, 16>;
static_assert(sizeof(vf16) == 64 && sizeof(vi16) == 64);
[[gnu::always_inline]] inline __m512 m512(const vf16& v) {
  __m512 r;
  std::memcpy(&r, &v, 64);
  return r;
}
[[gnu::always_inline]] inline __m512i m512i(const vi16& v) {
  __m512i r;
  std::memcpy(&r, &v, 64);
  return r;
}
[[gnu::always_inline]] inline vf16 as_vf(__m512 v) {
  vf16 r;
  std::memcpy(static_cast<void*>(&r), &v, 64);
  return r;
}
[[gnu::always_inline]] inline vi16 as_vi(__m512i v) {
  vi16 r;
  std::memcpy(static_cast<void*>(&r), &v, 64);
  return r;
}
}  // namespace simd512
#endif

/// Fragments per SIMD batch on this build: 16 with AVX-512, 8 with AVX/AVX2, 4 with SSE.
inline constexpr int kNativeLanes =
    stdx::native_simd<float>::size() < 4 ? 4 : static_cast<int>(stdx::native_simd<float>::size());

// ---------------------------------------------------------------------------------------------
// ScalarLanes<N>: the reference.
template <int N>
struct ScalarMask {
  bool m[N];
  friend ScalarMask operator&&(const ScalarMask& a, const ScalarMask& b) {
    ScalarMask r;
    for (int i = 0; i < N; ++i) r.m[i] = a.m[i] && b.m[i];
    return r;
  }
  friend ScalarMask operator||(const ScalarMask& a, const ScalarMask& b) {
    ScalarMask r;
    for (int i = 0; i < N; ++i) r.m[i] = a.m[i] || b.m[i];
    return r;
  }
  friend ScalarMask operator!(const ScalarMask& a) {
    ScalarMask r;
    for (int i = 0; i < N; ++i) r.m[i] = !a.m[i];
    return r;
  }
};

template <int N>
struct ScalarLanes {
  static constexpr int size = N;
  using mask_type = ScalarMask<N>;
  float v[N];

  ScalarLanes() = default;
  ScalarLanes(float s) {  // NOLINT: broadcast, as Cg promotes scalars
    for (int i = 0; i < N; ++i) v[i] = s;
  }
  static ScalarLanes load(const float* p) {
    ScalarLanes r;
    for (int i = 0; i < N; ++i) r.v[i] = p[i];
    return r;
  }
  void store(float* p) const {
    for (int i = 0; i < N; ++i) p[i] = v[i];
  }
  float operator[](int i) const { return v[i]; }
  void set(int i, float s) { v[i] = s; }

#define CG_SCALAR_BINOP(op)                                                       \
  friend ScalarLanes operator op(const ScalarLanes& a, const ScalarLanes& b) {    \
    ScalarLanes r;                                                                \
    for (int i = 0; i < N; ++i) r.v[i] = a.v[i] op b.v[i];                        \
    return r;                                                                     \
  }                                                                               \
  ScalarLanes& operator op##=(const ScalarLanes& b) { return *this = *this op b; }
  CG_SCALAR_BINOP(+)
  CG_SCALAR_BINOP(-)
  CG_SCALAR_BINOP(*)
  CG_SCALAR_BINOP(/)
#undef CG_SCALAR_BINOP
  friend ScalarLanes operator-(const ScalarLanes& a) {
    ScalarLanes r;
    for (int i = 0; i < N; ++i) r.v[i] = -a.v[i];
    return r;
  }
#define CG_SCALAR_CMP(op)                                                       \
  friend mask_type operator op(const ScalarLanes& a, const ScalarLanes& b) {    \
    mask_type r;                                                                \
    for (int i = 0; i < N; ++i) r.m[i] = a.v[i] op b.v[i];                      \
    return r;                                                                   \
  }
  CG_SCALAR_CMP(<)
  CG_SCALAR_CMP(<=)
  CG_SCALAR_CMP(>)
  CG_SCALAR_CMP(>=)
  CG_SCALAR_CMP(==)
  CG_SCALAR_CMP(!=)
#undef CG_SCALAR_CMP
};

// ---------------------------------------------------------------------------------------------
// SimdLanes<N>: the fast path, one std::experimental::simd value.
template <int N>
struct SimdLanes {
  static constexpr int size = N;
  using simd_type = stdx::fixed_size_simd<float, N>;
  using mask_type = stdx::fixed_size_simd_mask<float, N>;
  simd_type v;

  SimdLanes() = default;
  SimdLanes(float s) : v(s) {}  // NOLINT: broadcast
  explicit SimdLanes(const simd_type& s) : v(s) {}
  static SimdLanes load(const float* p) { return SimdLanes(simd_type(p, stdx::element_aligned)); }
  void store(float* p) const { v.copy_to(p, stdx::element_aligned); }
  float operator[](int i) const { return v[i]; }
  void set(int i, float s) { v[i] = s; }

#define CG_SIMD_BINOP(op)                                                                  \
  friend SimdLanes operator op(const SimdLanes& a, const SimdLanes& b) {                   \
    return SimdLanes(a.v op b.v);                                                          \
  }                                                                                        \
  SimdLanes& operator op##=(const SimdLanes& b) { return *this = *this op b; }
  CG_SIMD_BINOP(+)
  CG_SIMD_BINOP(-)
  CG_SIMD_BINOP(*)
  CG_SIMD_BINOP(/)
#undef CG_SIMD_BINOP
  friend SimdLanes operator-(const SimdLanes& a) { return SimdLanes(-a.v); }
#define CG_SIMD_CMP(op) \
  friend mask_type operator op(const SimdLanes& a, const SimdLanes& b) { return a.v op b.v; }
  CG_SIMD_CMP(<)
  CG_SIMD_CMP(<=)
  CG_SIMD_CMP(>)
  CG_SIMD_CMP(>=)
  CG_SIMD_CMP(==)
  CG_SIMD_CMP(!=)
#undef CG_SIMD_CMP
};

// ---------------------------------------------------------------------------------------------
// Traits and the lane-generic primitive operations every higher-level helper is built from.
template <class L> struct lane_traits;
template <> struct lane_traits<float> {
  static constexpr int size = 1;
  using mask_type = bool;
};
template <int N> struct lane_traits<ScalarLanes<N>> {
  static constexpr int size = N;
  using mask_type = ScalarMask<N>;
};
template <int N> struct lane_traits<SimdLanes<N>> {
  static constexpr int size = N;
  using mask_type = stdx::fixed_size_simd_mask<float, N>;
};

template <class L> inline constexpr int lanes_v = lane_traits<L>::size;
template <class L> using mask_t = typename lane_traits<L>::mask_type;

template <class L>
concept Lane = requires { lane_traits<L>::size; };

/// Read lane i (for float: the value itself).
inline float lane(float x, int) { return x; }
template <int N> float lane(const ScalarLanes<N>& x, int i) { return x.v[i]; }
template <int N> float lane(const SimdLanes<N>& x, int i) { return x.v[i]; }
inline bool lane(bool m, int) { return m; }
template <int N> bool lane(const ScalarMask<N>& m, int i) { return m.m[i]; }
template <int N> bool lane(const stdx::fixed_size_simd_mask<float, N>& m, int i) { return m[i]; }

/// Load N consecutive floats into a lane value, store it back.
template <class L> L load_lanes(const float* p) {
  if constexpr (std::is_same_v<L, float>) return *p;
  else return L::load(p);
}
template <class L> void store_lanes(const L& x, float* p) {
  if constexpr (std::is_same_v<L, float>) *p = x;
  else x.store(p);
}

/// Apply a scalar function lane by lane (pow, exp … have no SIMD form that is bit-exact
/// with the scalar library call, so both lane kinds go through the same scalar call).
template <class L, class F> L map_lanes(const L& x, F&& f) {
  if constexpr (std::is_same_v<L, float>) return f(x);
  else {
    alignas(64) float a[lanes_v<L>];
    store_lanes(x, a);
    for (int i = 0; i < lanes_v<L>; ++i) a[i] = f(a[i]);
    return load_lanes<L>(a);
  }
}
template <class L, class F> L map_lanes(const L& x, const L& y, F&& f) {
  if constexpr (std::is_same_v<L, float>) return f(x, y);
  else {
    alignas(64) float a[lanes_v<L>], b[lanes_v<L>];
    store_lanes(x, a);
    store_lanes(y, b);
    for (int i = 0; i < lanes_v<L>; ++i) a[i] = f(a[i], b[i]);
    return load_lanes<L>(a);
  }
}

// sqrt is correctly rounded in IEEE-754 both as a scalar and as a vector instruction.
inline float sqrt(float x) { return std::sqrt(x); }
template <int N> ScalarLanes<N> sqrt(const ScalarLanes<N>& x) {
  ScalarLanes<N> r;
  for (int i = 0; i < N; ++i) r.v[i] = std::sqrt(x.v[i]);
  return r;
}
template <int N> SimdLanes<N> sqrt(const SimdLanes<N>& x) {
#if defined(__AVX512F__) && defined(__GNUC__) && !defined(__clang__)
  // GCC 12's _mm512_sqrt_ps (used by stdx::sqrt) passes _mm512_undefined_ps() and trips
  // -Werror=uninitialized when inlined (GCC PR105593); the zero-masked form is the same vsqrtps.
  if constexpr (N == 16) {
    alignas(64) float a[16];
    x.v.copy_to(a, stdx::vector_aligned);
    _mm512_store_ps(a, _mm512_maskz_sqrt_ps(static_cast<__mmask16>(0xFFFF), _mm512_load_ps(a)));
    return SimdLanes<N>(typename SimdLanes<N>::simd_type(a, stdx::vector_aligned));
  }
#endif
  return SimdLanes<N>(stdx::sqrt(x.v));
}

// min/max follow Cg/GLSL: max(x, y) = x < y ? y : x (so a NaN in x is kept, one in y is dropped).
inline float min(float a, float b) { return b < a ? b : a; }
inline float max(float a, float b) { return a < b ? b : a; }
template <int N> ScalarLanes<N> min(const ScalarLanes<N>& a, const ScalarLanes<N>& b) {
  ScalarLanes<N> r;
  for (int i = 0; i < N; ++i) r.v[i] = b.v[i] < a.v[i] ? b.v[i] : a.v[i];
  return r;
}
template <int N> ScalarLanes<N> max(const ScalarLanes<N>& a, const ScalarLanes<N>& b) {
  ScalarLanes<N> r;
  for (int i = 0; i < N; ++i) r.v[i] = a.v[i] < b.v[i] ? b.v[i] : a.v[i];
  return r;
}
#if defined(__AVX512F__)
/// The 16 lanes through one AVX-512 min / max: vminps(b, a) is b < a ? b : a and vmaxps(b, a) is
/// b > a ? b : a, lane by lane, NaN included: exactly the selections below, in one operation.
template <int N, class Op>
SimdLanes<N> minmax512(const SimdLanes<N>& a, const SimdLanes<N>& b, Op op) {
  static_assert(N == 16 && std::is_same_v<typename SimdLanes<N>::simd_type, simd512::vf16>);
  return SimdLanes<N>(simd512::as_vf(op(simd512::m512(b.v), simd512::m512(a.v))));
}
#endif
template <int N> SimdLanes<N> min(const SimdLanes<N>& a, const SimdLanes<N>& b) {
#if defined(__AVX512F__)
  if constexpr (N == 16)
    return minmax512(a, b, [](__m512 x, __m512 y) { return _mm512_maskz_min_ps(0xFFFF, x, y); });
#endif
  auto r = a.v;
  stdx::where(b.v < a.v, r) = b.v;
  return SimdLanes<N>(r);
}
template <int N> SimdLanes<N> max(const SimdLanes<N>& a, const SimdLanes<N>& b) {
#if defined(__AVX512F__)
  if constexpr (N == 16)
    return minmax512(a, b, [](__m512 x, __m512 y) { return _mm512_maskz_max_ps(0xFFFF, x, y); });
#endif
  auto r = a.v;
  stdx::where(a.v < b.v, r) = b.v;
  return SimdLanes<N>(r);
}
template <class L> requires(!std::is_same_v<L, float>) L min(const L& a, float b) { return min(a, L(b)); }
template <class L> requires(!std::is_same_v<L, float>) L max(const L& a, float b) { return max(a, L(b)); }
template <class L> requires(!std::is_same_v<L, float>) L min(float a, const L& b) { return min(L(a), b); }
template <class L> requires(!std::is_same_v<L, float>) L max(float a, const L& b) { return max(L(a), b); }

/// select(m, a, b): a where m is true, else b (Cg's `m ? a : b` on lanes).
inline float select(bool m, float a, float b) { return m ? a : b; }
template <int N> ScalarLanes<N> select(const ScalarMask<N>& m, const ScalarLanes<N>& a, const ScalarLanes<N>& b) {
  ScalarLanes<N> r;
  for (int i = 0; i < N; ++i) r.v[i] = m.m[i] ? a.v[i] : b.v[i];
  return r;
}
template <int N> SimdLanes<N> select(const stdx::fixed_size_simd_mask<float, N>& m, const SimdLanes<N>& a,
                                     const SimdLanes<N>& b) {
  auto r = b.v;
  stdx::where(m, r) = a.v;
  return SimdLanes<N>(r);
}

inline bool any(bool m) { return m; }
inline bool all(bool m) { return m; }
template <int N> bool any(const ScalarMask<N>& m) { return std::any_of(m.m, m.m + N, [](bool b) { return b; }); }
template <int N> bool all(const ScalarMask<N>& m) { return std::all_of(m.m, m.m + N, [](bool b) { return b; }); }
template <int N> bool any(const stdx::fixed_size_simd_mask<float, N>& m) { return stdx::any_of(m); }
template <int N> bool all(const stdx::fixed_size_simd_mask<float, N>& m) { return stdx::all_of(m); }

inline float abs(float x) { return std::fabs(x); }
template <class L> requires(!std::is_same_v<L, float>) L abs(const L& x) {
  return map_lanes(x, [](float a) { return std::fabs(a); });
}
inline float floor(float x) { return std::floor(x); }
template <class L> requires(!std::is_same_v<L, float>) L floor(const L& x) {
  return map_lanes(x, [](float a) { return std::floor(a); });
}

/// A batch of single-pixel lanes (pipeline/raster.h packs the live pixels of partly live 4x4
/// blocks this way, for fragment programs that declare a kLodInput): each lane's quad
/// differences of that one input, computed from its whole quad before the pixel was packed, so
/// that tex2D at that input takes the level of detail the quad gives (programs/cg.h). Set for the
/// duration of one fragment-program call on this thread; null for batches of whole quads.
struct PixelLanes {
  const void* input;  ///< the Input member (a float2) the differences are of
  const float* dsdx;  ///< per lane: s at the quad's second pixel − s at its first
  const float* dtdx;
  const float* dsdy;  ///< per lane: s at the quad's third pixel − s at its first
  const float* dtdy;
};
inline thread_local const PixelLanes* t_pixel_lanes = nullptr;

/// Screen-space derivatives inside each 2x2 quad (coarse: one value per quad, as the GL allows
/// and as the texture LOD uses). ddx = right column − left column of the quad's top row,
/// ddy = bottom row − top row of its left column. For a single float there is no quad: 0.
inline float ddx(float) { return 0.0f; }
inline float ddy(float) { return 0.0f; }
template <class L> requires(!std::is_same_v<L, float>) L ddx(const L& x) {
  alignas(64) float a[lanes_v<L>], r[lanes_v<L>];
  store_lanes(x, a);
  for (int q = 0; q < lanes_v<L>; q += 4)
    for (int i = 0; i < 4; ++i) r[q + i] = a[q + 1] - a[q + 0];
  return load_lanes<L>(r);
}
template <class L> requires(!std::is_same_v<L, float>) L ddy(const L& x) {
  alignas(64) float a[lanes_v<L>], r[lanes_v<L>];
  store_lanes(x, a);
  for (int q = 0; q < lanes_v<L>; q += 4)
    for (int i = 0; i < 4; ++i) r[q + i] = a[q + 2] - a[q + 0];
  return load_lanes<L>(r);
}

}  // namespace cg
