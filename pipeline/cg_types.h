// Cg's vector and matrix types and built-in functions, over any lane type (see lanes.h).
//
// Inside a program body, CG_TYPES(L) brings the Cg spellings into scope:
//     float2 / float3 / float4 / float3x3 / float4x4     (lanes of L)
// Uniforms are plain (L = float): cg::float3_t<float> lightPosition, cg::float4x4_t<float> MVP.
//
// Conventions that matter for getting Cg's results:
//   - float3x3(a, b, c) has a, b, c as ROWS; mul(M, v) = (row0·v, row1·v, row2·v).
//   - normalize(v) = v * (1 / sqrt(dot(v, v))), exactly that sequence of float operations.
//   - dot(a, b) sums left to right: a.x*b.x + a.y*b.y + a.z*b.z (+ a.w*b.w).
//   - saturate(x) = min(max(0, x), 1) with Cg's max, so saturate(NaN) = 0 (documented choice: on
//     the GPUs Cg targeted, saturate is a clamp that maps NaN to 0).
#pragma once

#include <cmath>

#include "lanes.h"

namespace cg {

template <class L> struct float2_t;
template <class L> struct float3_t;
template <class L> struct float4_t;

template <class L>
struct float2_t {
  L x, y;
  float2_t() = default;
  float2_t(L x_, L y_) : x(x_), y(y_) {}
  explicit float2_t(float s) requires(!std::is_same_v<L, float>) : x(s), y(s) {}
  explicit float2_t(L s) : x(s), y(s) {}
  L& operator[](int i) { return i == 0 ? x : y; }
  const L& operator[](int i) const { return i == 0 ? x : y; }
  static constexpr int components = 2;
};

template <class L>
struct float3_t {
  L x, y, z;
  float3_t() = default;
  float3_t(L x_, L y_, L z_) : x(x_), y(y_), z(z_) {}
  explicit float3_t(L s) : x(s), y(s), z(s) {}
  explicit float3_t(float s) requires(!std::is_same_v<L, float>) : x(s), y(s), z(s) {}
  /// Broadcast a uniform (float3_t<float>) to every lane.
  template <class U>
    requires(std::is_same_v<U, float> && !std::is_same_v<L, float>)
  explicit float3_t(const float3_t<U>& u) : x(u.x), y(u.y), z(u.z) {}
  float2_t<L> xy() const { return {x, y}; }
  L& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
  const L& operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
  static constexpr int components = 3;
};

template <class L>
struct float4_t {
  L x, y, z, w;
  float4_t() = default;
  float4_t(L x_, L y_, L z_, L w_) : x(x_), y(y_), z(z_), w(w_) {}
  float4_t(const float3_t<L>& v, L w_) : x(v.x), y(v.y), z(v.z), w(w_) {}
  explicit float4_t(L s) : x(s), y(s), z(s), w(s) {}
  explicit float4_t(float s) requires(!std::is_same_v<L, float>) : x(s), y(s), z(s), w(s) {}
  template <class U>
    requires(std::is_same_v<U, float> && !std::is_same_v<L, float>)
  explicit float4_t(const float4_t<U>& u) : x(u.x), y(u.y), z(u.z), w(u.w) {}
  float3_t<L> xyz() const { return {x, y, z}; }
  float3_t<L> rgb() const { return {x, y, z}; }
  float2_t<L> xy() const { return {x, y}; }
  L& operator[](int i) { return i == 0 ? x : i == 1 ? y : i == 2 ? z : w; }
  const L& operator[](int i) const { return i == 0 ? x : i == 1 ? y : i == 2 ? z : w; }
  static constexpr int components = 4;
};

/// Rows, as Cg's float3x3(a, b, c).
template <class L>
struct float3x3_t {
  float3_t<L> row[3];
  float3x3_t() = default;
  float3x3_t(const float3_t<L>& a, const float3_t<L>& b, const float3_t<L>& c) : row{a, b, c} {}
};
/// Rows; m.row[i][j] is element (i, j). Built from a column-major GL matrix with from_gl().
template <class L>
struct float4x4_t {
  float4_t<L> row[4];
};

// ---- component-wise arithmetic ---------------------------------------------------------------
#define CG_VEC_OPS(T, N)                                                                         \
  template <class L> T<L> operator+(const T<L>& a, const T<L>& b) { T<L> r; for (int i = 0; i < N; ++i) r[i] = a[i] + b[i]; return r; } \
  template <class L> T<L> operator-(const T<L>& a, const T<L>& b) { T<L> r; for (int i = 0; i < N; ++i) r[i] = a[i] - b[i]; return r; } \
  template <class L> T<L> operator*(const T<L>& a, const T<L>& b) { T<L> r; for (int i = 0; i < N; ++i) r[i] = a[i] * b[i]; return r; } \
  template <class L> T<L> operator/(const T<L>& a, const T<L>& b) { T<L> r; for (int i = 0; i < N; ++i) r[i] = a[i] / b[i]; return r; } \
  template <class L> T<L> operator-(const T<L>& a) { T<L> r; for (int i = 0; i < N; ++i) r[i] = -a[i]; return r; } \
  template <class L> T<L> operator*(const T<L>& a, const L& s) { T<L> r; for (int i = 0; i < N; ++i) r[i] = a[i] * s; return r; } \
  template <class L> T<L> operator*(const L& s, const T<L>& a) { T<L> r; for (int i = 0; i < N; ++i) r[i] = s * a[i]; return r; } \
  template <class L> T<L> operator/(const T<L>& a, const L& s) { T<L> r; for (int i = 0; i < N; ++i) r[i] = a[i] / s; return r; } \
  template <class L, class S> requires(std::is_arithmetic_v<S> && !std::is_same_v<S, L>) \
  T<L> operator*(const T<L>& a, S s) { return a * L(static_cast<float>(s)); } \
  template <class L, class S> requires(std::is_arithmetic_v<S> && !std::is_same_v<S, L>) \
  T<L> operator*(S s, const T<L>& a) { return L(static_cast<float>(s)) * a; } \
  template <class L, class S> requires(std::is_arithmetic_v<S> && !std::is_same_v<S, L>) \
  T<L> operator/(const T<L>& a, S s) { return a / L(static_cast<float>(s)); } \
  template <class L, class S> requires(std::is_arithmetic_v<S>) \
  T<L> operator-(const T<L>& a, S s) { return a - T<L>(L(static_cast<float>(s))); } \
  template <class L, class S> requires(std::is_arithmetic_v<S>) \
  T<L> operator+(const T<L>& a, S s) { return a + T<L>(L(static_cast<float>(s))); } \
  template <class L> T<L>& operator+=(T<L>& a, const T<L>& b) { return a = a + b; }                \
  template <class L> T<L>& operator-=(T<L>& a, const T<L>& b) { return a = a - b; }                \
  template <class L> T<L>& operator*=(T<L>& a, const T<L>& b) { return a = a * b; }
CG_VEC_OPS(float2_t, 2)
CG_VEC_OPS(float3_t, 3)
CG_VEC_OPS(float4_t, 4)
#undef CG_VEC_OPS

// ---- geometric functions ---------------------------------------------------------------------
template <class L> L dot(const float2_t<L>& a, const float2_t<L>& b) { return a.x * b.x + a.y * b.y; }
template <class L> L dot(const float3_t<L>& a, const float3_t<L>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class L> L dot(const float4_t<L>& a, const float4_t<L>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}
template <class L> float3_t<L> cross(const float3_t<L>& a, const float3_t<L>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class L> L length(const float3_t<L>& v) { return sqrt(dot(v, v)); }
template <class V> V normalize(const V& v) {
  using L = decltype(v.x);
  return v * (L(1.0f) / sqrt(dot(v, v)));
}

// max(0, x), not max(x, 0): Cg's max keeps a NaN only in its first operand, so this maps NaN to 0.
template <class L> L saturate(const L& x) requires Lane<L> { return min(max(L(0.0f), x), L(1.0f)); }
template <class L> float3_t<L> saturate(const float3_t<L>& v) { return {saturate(v.x), saturate(v.y), saturate(v.z)}; }
template <class L> float4_t<L> saturate(const float4_t<L>& v) {
  return {saturate(v.x), saturate(v.y), saturate(v.z), saturate(v.w)};
}
template <class L> L lerp(const L& a, const L& b, const L& t) requires Lane<L> { return a + t * (b - a); }
template <class L> float3_t<L> lerp(const float3_t<L>& a, const float3_t<L>& b, const L& t) { return a + (b - a) * t; }
template <class L> L pow(const L& x, const L& y) requires Lane<L> {
  return map_lanes(x, y, [](float a, float b) { return std::pow(a, b); });
}
template <class L> requires(!std::is_same_v<L, float>) L pow(const L& x, float y) { return pow(x, L(y)); }
template <class L> float3_t<L> max(const float3_t<L>& a, const float3_t<L>& b) {
  return {max(a.x, b.x), max(a.y, b.y), max(a.z, b.z)};
}
template <class L> float3_t<L> min(const float3_t<L>& a, const float3_t<L>& b) {
  return {min(a.x, b.x), min(a.y, b.y), min(a.z, b.z)};
}
template <class L> float3_t<L> select(const mask_t<L>& m, const float3_t<L>& a, const float3_t<L>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
template <class L> float4_t<L> select(const mask_t<L>& m, const float4_t<L>& a, const float4_t<L>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z), select(m, a.w, b.w)};
}

// ---- matrices (Cg's mul with the row convention) ---------------------------------------------
/// mul(M, v) for a uniform matrix and lane vectors: (row_i · v).
template <class L> float4_t<L> mul(const float4x4_t<float>& m, const float4_t<L>& v) {
  float4_t<L> r;
  for (int i = 0; i < 4; ++i) {
    const float4_t<float>& a = m.row[i];
    r[i] = L(a.x) * v.x + L(a.y) * v.y + L(a.z) * v.z + L(a.w) * v.w;
  }
  return r;
}
template <class L> float3_t<L> mul(const float3x3_t<L>& m, const float3_t<L>& v) {
  return {dot(m.row[0], v), dot(m.row[1], v), dot(m.row[2], v)};
}
/// Matrix product in the row convention: (a*b)(i,j) = sum_k a(i,k) b(k,j).
inline float4x4_t<float> mul(const float4x4_t<float>& a, const float4x4_t<float>& b) {
  float4x4_t<float> r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      float s = 0.0f;
      for (int k = 0; k < 4; ++k) s += a.row[i][k] * b.row[k][j];
      r.row[i][j] = s;
    }
  return r;
}
/// From a column-major array (OpenGL/GLM storage): element (row i, column j) = m[j*4 + i].
inline float4x4_t<float> from_gl(const float* m) {
  float4x4_t<float> r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r.row[i][j] = m[j * 4 + i];
  return r;
}

/// Semantics of varyings, by Cg binding name.
enum class Semantic : int {
  POSITION = 0, NORMAL, COLOR0, COLOR1,
  TEXCOORD0, TEXCOORD1, TEXCOORD2, TEXCOORD3, TEXCOORD4, TEXCOORD5, TEXCOORD6, TEXCOORD7,
};
constexpr const char* semantic_name(Semantic s) {
  constexpr const char* names[] = {"POSITION",  "NORMAL",    "COLOR0",    "COLOR1",   "TEXCOORD0", "TEXCOORD1",
                                   "TEXCOORD2", "TEXCOORD3", "TEXCOORD4", "TEXCOORD5", "TEXCOORD6", "TEXCOORD7"};
  return names[static_cast<int>(s)];
}

/// One member of a program's input/output struct with its Cg semantic and its name,
/// e.g. cg::bind(&Output::lightDirection, cg::Semantic::TEXCOORD1, "lightDirection").
template <class S, class M>
struct Binding {
  M S::*member;
  Semantic semantic;
  const char* name;
  using struct_type = S;
  using member_type = M;
  static constexpr int components = M::components;
};
template <class S, class M>
constexpr Binding<S, M> bind(M S::*member, Semantic semantic, const char* name) {
  return {member, semantic, name};
}

}  // namespace cg

/// Cg spellings of the lane types inside a program body.
#define CG_TYPES(L)                         \
  using float2 [[maybe_unused]] = ::cg::float2_t<L>;        \
  using float3 [[maybe_unused]] = ::cg::float3_t<L>;        \
  using float4 [[maybe_unused]] = ::cg::float4_t<L>;        \
  using float3x3 [[maybe_unused]] = ::cg::float3x3_t<L>;    \
  using float4x4 [[maybe_unused]] = ::cg::float4x4_t<L>
