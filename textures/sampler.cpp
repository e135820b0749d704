// Texture units: LOD, wrap, NEAREST/LINEAR/mipmap filtering of 2D and cube textures, and the
// normalize-by-math stand-ins for a normalization cube map. See textures/README.md for the rules.
//
// Structure: the public entry points switch once per call on format, precision and sRGB, and call
// a loop templated on them (no virtual calls, no format switch per texel). Per lane only the
// filter/level choice and the wrap mode branch, both on values constant over the call or the quad.
#include "textures/sampler.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <experimental/simd>
#include <type_traits>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "pipeline/counters.h"
#include "textures/enum_names.h"
#include "textures/lod_log2.h"
#include "textures/normalizers.h"
#include "textures/normcube.h"
#include "textures/sampler_fast.h"
#include "textures/sampler_reference.h"
#include "textures/simd16.h"
#include "textures/texel_codec.h"
#include "textures/texture.h"

namespace tex {

namespace {

using namespace fast;  // textures/sampler_fast.h: the 16-lane pieces, kMaxLevels, CGT_INLINE

struct LevelView {
  const uint8_t* data = nullptr;
  int w = 1, h = 1;
  float fw = 1.0f, fh = 1.0f;
  bool pow2w = true, pow2h = true;
};

int fill_levels(const Texture2D& tex, LevelView* views) {
  const int nl = std::min(tex.levels(), kMaxLevels);
  for (int l = 0; l < nl; ++l) {
    const Level& lv = tex.level(l);
    views[l].data = lv.data.data();
    views[l].w = lv.width;
    views[l].h = lv.height;
    views[l].fw = static_cast<float>(lv.width);
    views[l].fh = static_cast<float>(lv.height);
    views[l].pow2w = (lv.width & (lv.width - 1)) == 0;
    views[l].pow2h = (lv.height & (lv.height - 1)) == 0;
  }
  return nl;
}

// ---- coordinates ------------------------------------------------------------------------------

/// NaN -> 0; ±inf and huge values clamped to ±1e30 so that coordinate * size stays finite.
CGT_INLINE float sanitize(float c) {
  if (!(c == c)) return 0.0f;
  return std::clamp(c, -1e30f, 1e30f);
}

/// A float that holds an integer (floor's result) to int64 without overflow.
CGT_INLINE int64_t to_index(float f) {
  constexpr float kLimit = 4.0e18f;
  return static_cast<int64_t>(std::clamp(f, -kLimit, kLimit));
}

/// GL 4.6 Table 8.20 on an integer texel coordinate.
CGT_INLINE int wrap_index(int64_t i, int size, Wrap mode, bool pow2) {
  switch (mode) {
    case Wrap::Repeat:
      if (pow2) return static_cast<int>(i & (size - 1));
      return static_cast<int>(((i % size) + size) % size);
    case Wrap::ClampToEdge: return static_cast<int>(i < 0 ? 0 : (i >= size ? size - 1 : i));
    case Wrap::MirroredRepeat: {
      const int64_t two = 2 * static_cast<int64_t>(size);
      const int64_t m = ((i % two) + two) % two;
      return static_cast<int>(m < size ? m : two - 1 - m);
    }
  }
  return 0;
}

struct Axis {
  int i0, i1;
  float frac;
};

/// LINEAR: u = coord * size − 0.5, i0 = floor(u), i1 = i0 + 1 (each wrapped), frac = u − floor(u).
CGT_INLINE Axis linear_axis(float coord, float fsize, int size, Wrap mode, bool pow2) {
  const float u = sanitize(coord) * fsize - 0.5f;
  const float fl = std::floor(u);
  const int64_t k = to_index(fl);
  return {wrap_index(k, size, mode, pow2), wrap_index(k + 1, size, mode, pow2), u - fl};
}
/// NEAREST: i = floor(coord * size), wrapped.
CGT_INLINE int nearest_axis(float coord, float fsize, int size, Wrap mode, bool pow2) {
  return wrap_index(to_index(std::floor(sanitize(coord) * fsize)), size, mode, pow2);
}

/// Weight quantisation of the Hardware precision: round(frac * 256), half up; frac in [0, 1).
CGT_INLINE uint32_t quantize_weight(float frac) { return static_cast<uint32_t>(frac * 256.0f + 0.5f); }

// ---- formats ----------------------------------------------------------------------------------

/// byte / 255.0f for every byte, correctly rounded as the division is.
struct Unorm8Table {
  float v[256];
  constexpr Unorm8Table() : v() {
    for (int i = 0; i < 256; ++i) v[i] = static_cast<float>(i) / 255.0f;
  }
  float operator[](uint8_t i) const { return v[i]; }
};
constexpr Unorm8Table kUnorm8{};

template <Format F> struct Traits;
#define CGT_TRAITS(F, NC, T)                   \
  template <> struct Traits<Format::F> {       \
    static constexpr int nc = NC;              \
    using type = T;                            \
  };
CGT_TRAITS(R8, 1, uint8_t)
CGT_TRAITS(RG8, 2, uint8_t)
CGT_TRAITS(RGB8, 3, uint8_t)
CGT_TRAITS(RGBA8, 4, uint8_t)
CGT_TRAITS(RGB16, 3, uint16_t)
CGT_TRAITS(RGBA16, 4, uint16_t)
CGT_TRAITS(R32F, 1, float)
CGT_TRAITS(RGB32F, 3, float)
CGT_TRAITS(RGBA32F, 4, float)
#undef CGT_TRAITS

/// The per-format, per-precision filtering kernels. kInt: UNORM texels kept as integer codes and
/// blended in integer (Hardware, no sRGB); otherwise float. kHw: weights quantised to 8 bits.
template <Format F, bool kHw, bool kSrgb>
struct FilterKernel {
  static constexpr int NC = Traits<F>::nc;
  using T = typename Traits<F>::type;
  static constexpr bool kFloatTexels = std::is_same_v<T, float>;
  static constexpr bool hardware = kHw;
  static constexpr bool kInt = kHw && !kFloatTexels && !kSrgb;
  static constexpr uint32_t kMaxCode = std::is_same_v<T, uint8_t> ? 255u : 65535u;
  using Acc = std::conditional_t<kInt, uint32_t, float>;
  static constexpr int kBpt = NC * static_cast<int>(sizeof(T));

  [[gnu::always_inline]] static const uint8_t* at(const LevelView& L, int x, int y) {
    return L.data + (static_cast<size_t>(y) * static_cast<size_t>(L.w) + static_cast<size_t>(x)) * kBpt;
  }
  [[gnu::always_inline]] static T raw(const uint8_t* p, int c) {
    T v;
    std::memcpy(&v, p + c * sizeof(T), sizeof(T));
    return v;
  }
  /// Decoded float value of channel c.
  [[gnu::always_inline]] static float decode(const uint8_t* p, int c) {
    const T v = raw(p, c);
    if constexpr (kFloatTexels) {
      return v;
    } else if constexpr (std::is_same_v<T, uint8_t>) {
      if constexpr (kSrgb) {
        if (c < 3) return detail::srgb_to_linear_table()[v];
      }
      return kUnorm8[v];  // = v / 255.0f, from a table (a division per texel is the slow part)
    } else {
      return static_cast<float>(v) / 65535.0f;
    }
  }
  [[gnu::always_inline]] static void fetch(const uint8_t* p, Acc (&r)[4]) {
    for (int c = 0; c < NC; ++c) {
      if constexpr (kInt) r[c] = static_cast<uint32_t>(raw(p, c)) << 16;
      else r[c] = decode(p, c);
    }
  }

  [[gnu::always_inline]] static void nearest(const LevelView& L, const SamplerState& st, float s, float t, Acc (&r)[4]) {
    const int x = nearest_axis(s, L.fw, L.w, st.wrap_s, L.pow2w);
    const int y = nearest_axis(t, L.fh, L.h, st.wrap_t, L.pow2h);
    fetch(at(L, x, y), r);
  }

  /// Bilinear blend of the four texels given their addresses and the axis fractions.
  [[gnu::always_inline]] static void blend(const uint8_t* p00, const uint8_t* p10, const uint8_t* p01, const uint8_t* p11, float a,
                    float b, Acc (&r)[4]) {
    if constexpr (kInt) {
      // 8-bit weights; every product and sum exact in uint32 (<= 65535 * 65536).
      const uint32_t a1 = quantize_weight(a), b1 = quantize_weight(b);
      const uint32_t a0 = 256 - a1, b0 = 256 - b1;
      for (int c = 0; c < NC; ++c) {
        const uint32_t lo = raw(p00, c) * a0 + raw(p10, c) * a1;
        const uint32_t hi = raw(p01, c) * a0 + raw(p11, c) * a1;
        r[c] = lo * b0 + hi * b1;
      }
    } else {
      if constexpr (kHw) {
        a = static_cast<float>(quantize_weight(a)) * (1.0f / 256.0f);
        b = static_cast<float>(quantize_weight(b)) * (1.0f / 256.0f);
      }
      const float w00 = (1.0f - a) * (1.0f - b), w10 = a * (1.0f - b), w01 = (1.0f - a) * b, w11 = a * b;
      for (int c = 0; c < NC; ++c)
        r[c] = w00 * decode(p00, c) + w10 * decode(p10, c) + w01 * decode(p01, c) + w11 * decode(p11, c);
    }
  }

  [[gnu::always_inline]] static void linear(const LevelView& L, const SamplerState& st, float s, float t, Acc (&r)[4]) {
    const Axis ax = linear_axis(s, L.fw, L.w, st.wrap_s, L.pow2w);
    const Axis ay = linear_axis(t, L.fh, L.h, st.wrap_t, L.pow2h);
    blend(at(L, ax.i0, ay.i0), at(L, ax.i1, ay.i0), at(L, ax.i0, ay.i1), at(L, ax.i1, ay.i1), ax.frac, ay.frac, r);
  }

  [[gnu::always_inline]] static void sample_level(const LevelView& L, const SamplerState& st, bool lin, float s, float t, Acc (&r)[4]) {
    if (lin) linear(L, st, s, t, r);
    else nearest(L, st, s, t, r);
  }

  /// Acc of one level to float.
  [[gnu::always_inline]] static float finish1(Acc v) {
    if constexpr (kInt) return static_cast<float>(static_cast<double>(v) / (kMaxCode * 65536.0));
    else return v;
  }
};

// ---- level of detail --------------------------------------------------------------------------

/// What one lane samples: base level d1 (and d2 with weight frac when two levels), LINEAR or not.
struct LevelChoice {
  int d1 = 0, d2 = 0;
  float frac = 0.0f;
  bool two = false;
  bool linear = false;
};

/// GL 4.6 §8.14: magnification when lambda <= 0 (c = 0) or lambda is NaN; then mipmap selection.
CGT_INLINE LevelChoice choose_levels(const SamplerState& st, float lambda, int q) {
  LevelChoice c;
  if (!(lambda > 0.0f)) {
    c.linear = filter_is_linear(st.mag_filter);
    return c;
  }
  const Filter f = st.min_filter;
  c.linear = filter_is_linear(f);
  if (f == Filter::Nearest || f == Filter::Linear || q == 0) return c;
  lambda = std::min(lambda, 64.0f);
  if (f == Filter::NearestMipmapNearest || f == Filter::LinearMipmapNearest) {
    const int d = lambda <= 0.5f ? 0 : static_cast<int>(std::ceil(lambda + 0.5f)) - 1;
    c.d1 = std::min(d, q);
    return c;
  }
  if (lambda >= static_cast<float>(q)) {
    c.d1 = q;
    return c;
  }
  const float fl = std::floor(lambda);
  c.d1 = static_cast<int>(fl);
  c.d2 = c.d1 + 1;
  c.frac = lambda - fl;
  c.two = true;
  return c;
}

/// lambda = log2(rho) + bias from the differences of a quad (in texel units of the base level).
/// Without a bias, rho <= 1 (or NaN) is magnification whatever log2 gives, and choose_levels uses
/// lambda for nothing else, so such a quad gets lambda 0 without a log2: the same level choice.
inline float quad_lambda(float dudx, float dvdx, float dudy, float dvdy, float bias) {
  const float rx = std::sqrt(dudx * dudx + dvdx * dvdx);
  const float ry = std::sqrt(dudy * dudy + dvdy * dvdy);
  const float rho = std::max(rx, ry);
  if (bias == 0.0f && !(rho > 1.0f)) return 0.0f;
  return lod_log2(rho) + bias;
}

/// lambda for every lane: per quad from coarse differences when n % 4 == 0, else the explicit lod.
void lane_lambdas(const float* s, const float* t, int n, float w0, float h0, float lod, float bias, float* lam) {
  if (n % 4 == 0) {
    for (int q = 0; q < n; q += 4) {
      const float l = quad_lambda((s[q + 1] - s[q]) * w0, (t[q + 1] - t[q]) * h0, (s[q + 2] - s[q]) * w0,
                                  (t[q + 2] - t[q]) * h0, bias);
      lam[q] = lam[q + 1] = lam[q + 2] = lam[q + 3] = l;
    }
  } else {
    for (int i = 0; i < n; ++i) lam[i] = lod + bias;
  }
}

/// lambda for lanes 0 … m−1 of base + i, each from its own quad's differences (LaneDerivatives):
/// the operations lane_lambdas performs on the quad's lanes.
void lane_lambdas(const LaneDerivatives& d, int base, int m, float w0, float h0, float bias, float* lam) {
  for (int i = 0; i < m; ++i) {
    const int k = base + i;
    lam[i] = quad_lambda(d.dsdx[k] * w0, d.dtdx[k] * h0, d.dsdy[k] * w0, d.dtdy[k] * h0, bias);
  }
}

/// Sample one lane (2D or one cube face) given its levels and lambda. Writes 4 floats to res.
template <class K>
CGT_INLINE void sample_lane(const LevelView* views, int q, const SamplerState& st, float lambda, float s, float t,
                        float (&res)[4], uint64_t& texels) {
  using Acc = typename K::Acc;
  const LevelChoice c = choose_levels(st, lambda, q);
  Acc a[4] = {};
  K::sample_level(views[c.d1], st, c.linear, s, t, a);
  const uint64_t per_level = c.linear ? 4 : 1;
  res[0] = 0.0f, res[1] = 0.0f, res[2] = 0.0f, res[3] = 1.0f;
  if (!c.two) {
    texels += per_level;
    for (int ch = 0; ch < K::NC; ++ch) res[ch] = K::finish1(a[ch]);
    return;
  }
  texels += 2 * per_level;
  Acc b[4] = {};
  K::sample_level(views[c.d2], st, c.linear, s, t, b);
  if constexpr (K::kInt) {
    const uint64_t f1 = quantize_weight(c.frac), f0 = 256 - f1;
    for (int ch = 0; ch < K::NC; ++ch) {
      const uint64_t v = a[ch] * f0 + b[ch] * f1;
      res[ch] = static_cast<float>(static_cast<double>(v) / (K::kMaxCode * 16777216.0));
    }
  } else {
    float f = c.frac;
    if constexpr (K::hardware) f = static_cast<float>(quantize_weight(f)) * (1.0f / 256.0f);
    for (int ch = 0; ch < K::NC; ++ch) res[ch] = (1.0f - f) * a[ch] + f * b[ch];
  }
}

template <class K>
void sample2D_impl(const Texture2D& tex, const SamplerState& st, const float* s, const float* t, int n, float* out,
                   float lod, const LaneDerivatives* d, uint64_t& texels) {
  LevelView views[kMaxLevels];
  const int nl = fill_levels(tex, views);
  const int q = nl - 1;
  constexpr int kChunk = 64;
  float lam[kChunk];
  for (int base = 0; base < n; base += kChunk) {
    const int m = std::min(kChunk, n - base);
    // Chunks are multiples of 4, so quads never straddle a chunk and n % 4 decides as for the whole call.
    if (needs_lod(st, nl)) {
      if (d != nullptr) lane_lambdas(*d, base, m, views[0].fw, views[0].fh, st.lod_bias, lam);
      else if (n % 4 == 0) lane_lambdas(s + base, t + base, m, views[0].fw, views[0].fh, lod, st.lod_bias, lam);
      else std::fill(lam, lam + m, lod + st.lod_bias);
    } else {
      std::fill(lam, lam + m, 0.0f);
    }
    for (int i = 0; i < m; ++i) {
      float r[4];
      sample_lane<K>(views, q, st, lam[i], s[base + i], t[base + i], r, texels);
      for (int c = 0; c < 4; ++c) out[c * n + base + i] = r[c];
    }
  }
}

// ---- cube maps --------------------------------------------------------------------------------

struct FaceST {
  int face;
  float s, t;
};

/// (sc, tc, ma) of a direction on a given face (Table 8.19), ma signed along the face's axis.
inline void face_axes(int face, float x, float y, float z, float& sc, float& tc, float& ma) {
  switch (face) {
    case 0: sc = -z, tc = -y, ma = x; break;
    case 1: sc = z, tc = -y, ma = -x; break;
    case 2: sc = x, tc = z, ma = y; break;
    case 3: sc = x, tc = -z, ma = -y; break;
    case 4: sc = x, tc = -y, ma = z; break;
    default: sc = -x, tc = -y, ma = -z; break;
  }
}

CGT_INLINE float face_coord(float c, float ma) {
  const float v = 0.5f * (c / ma + 1.0f);
  return v == v ? v : 0.5f;
}

/// GL 4.6 Table 8.19 with the tie rule z before y before x (see sampler.h).
CGT_INLINE CubeCoord select_face(float x, float y, float z) {
  if (!(x == x) || !(y == y) || !(z == z)) return {4, 0.5f, 0.5f};
  const float ax = std::fabs(x), ay = std::fabs(y), az = std::fabs(z);
  int face;
  float sc, tc, ma;
  if (az >= ax && az >= ay) {
    face = z >= 0.0f ? 4 : 5;
    ma = az;
    sc = z >= 0.0f ? x : -x;
    tc = -y;
  } else if (ay >= ax) {
    face = y >= 0.0f ? 2 : 3;
    ma = ay;
    sc = x;
    tc = y >= 0.0f ? z : -z;
  } else {
    face = x >= 0.0f ? 0 : 1;
    ma = ax;
    sc = x >= 0.0f ? -z : z;
    tc = -y;
  }
  if (ma == 0.0f) return {4, 0.5f, 0.5f};
  return {face, face_coord(sc, ma), face_coord(tc, ma)};
}

/// (s, t) of a direction projected onto a given face (for the LOD of a quad).
inline void project_on_face(int face, float x, float y, float z, float& s, float& t) {
  float sc, tc, ma;
  face_axes(face, x, y, z, sc, tc, ma);
  if (!(ma > 0.0f)) {
    s = t = 0.5f;
    return;
  }
  s = face_coord(sc, ma);
  t = face_coord(tc, ma);
}

/// Seamless filtering: the texel (i, j) of face f of a size-N level, where i or j may be −1 or N;
/// returns false for a corner (both outside), whose value is the average of the other three.
template <class K>
bool seamless_texel(const LevelView* all, int level, int f, int i, int j, float (&v)[4]) {
  const int N = all[f * kMaxLevels + level].w;
  const bool iout = i < 0 || i >= N, jout = j < 0 || j >= N;
  if (iout && jout) return false;
  int face = f;
  if (iout || jout) {
    // The direction through the (virtual) texel centre lands on the neighbouring face.
    const auto d = cube_texel_direction(static_cast<CubeFace>(f), i, j, N);
    const CubeCoord cc = select_face(static_cast<float>(d[0]), static_cast<float>(d[1]), static_cast<float>(d[2]));
    face = cc.face;
    i = std::clamp(static_cast<int>(std::floor(cc.s * static_cast<float>(N))), 0, N - 1);
    j = std::clamp(static_cast<int>(std::floor(cc.t * static_cast<float>(N))), 0, N - 1);
  }
  const uint8_t* p = K::at(all[face * kMaxLevels + level], i, j);
  for (int c = 0; c < K::NC; ++c) v[c] = K::decode(p, c);
  return true;
}

/// One seamless level lookup (float blend; Hardware quantises the weights). r: NC floats.
template <class K>
void seamless_level(const LevelView* all, int level, int face, bool lin, float s, float t, float (&r)[4]) {
  const LevelView& L = all[face * kMaxLevels + level];
  const int N = L.w;
  if (!lin) {
    const int x = std::clamp(static_cast<int>(std::floor(sanitize(s) * L.fw)), 0, N - 1);
    const int y = std::clamp(static_cast<int>(std::floor(sanitize(t) * L.fh)), 0, N - 1);
    const uint8_t* p = K::at(L, x, y);
    for (int c = 0; c < K::NC; ++c) r[c] = K::decode(p, c);
    return;
  }
  const float u = sanitize(s) * L.fw - 0.5f, w = sanitize(t) * L.fh - 0.5f;
  const float fu = std::floor(u), fv = std::floor(w);
  float a = u - fu, b = w - fv;
  // s, t are in [0, 1], so the footprint is at most one texel outside the face.
  const int i0 = std::clamp(static_cast<int>(fu), -1, N - 1), j0 = std::clamp(static_cast<int>(fv), -1, N - 1);
  float tx[4][4] = {};
  bool ok[4];
  ok[0] = seamless_texel<K>(all, level, face, i0, j0, tx[0]);
  ok[1] = seamless_texel<K>(all, level, face, i0 + 1, j0, tx[1]);
  ok[2] = seamless_texel<K>(all, level, face, i0, j0 + 1, tx[2]);
  ok[3] = seamless_texel<K>(all, level, face, i0 + 1, j0 + 1, tx[3]);
  for (int k = 0; k < 4; ++k) {
    if (ok[k]) continue;
    for (int c = 0; c < K::NC; ++c) {
      float sum = 0.0f;
      for (int o = 0; o < 4; ++o)
        if (o != k) sum += tx[o][c];
      tx[k][c] = sum / 3.0f;
    }
  }
  if constexpr (K::hardware) {
    a = static_cast<float>(quantize_weight(a)) * (1.0f / 256.0f);
    b = static_cast<float>(quantize_weight(b)) * (1.0f / 256.0f);
  }
  const float w00 = (1.0f - a) * (1.0f - b), w10 = a * (1.0f - b), w01 = (1.0f - a) * b, w11 = a * b;
  for (int c = 0; c < K::NC; ++c) r[c] = w00 * tx[0][c] + w10 * tx[1][c] + w01 * tx[2][c] + w11 * tx[3][c];
}

template <class K>
void sampleCube_impl(const TextureCube& cube, const SamplerState& st, const float* x, const float* y,
                     const float* z, int n, float* out, float lod, uint64_t& texels) {
  const int nl = std::min(cube.face(0).levels(), kMaxLevels);
  // views[face * kMaxLevels + level]
  LevelView views[kMaxLevels * 6];
  for (int f = 0; f < 6; ++f) fill_levels(cube.face(f), views + f * kMaxLevels);
  const int q = nl - 1;
  const float size = static_cast<float>(cube.size());
  const bool lod_needed = needs_lod(st, nl);
  for (int i = 0; i < n; ++i) {
    const CubeCoord cc = select_face(x[i], y[i], z[i]);
    float lambda = 0.0f;
    if (lod_needed) {
      if (n % 4 == 0) {
        // Per quad: lanes 0, 1, 2 projected onto the face lane 0 selects.
        const int b = i & ~3;
        const CubeCoord c0 = i == b ? cc : select_face(x[b], y[b], z[b]);
        float s1, t1, s2, t2;
        project_on_face(c0.face, x[b + 1], y[b + 1], z[b + 1], s1, t1);
        project_on_face(c0.face, x[b + 2], y[b + 2], z[b + 2], s2, t2);
        lambda = quad_lambda((s1 - c0.s) * size, (t1 - c0.t) * size, (s2 - c0.s) * size, (t2 - c0.t) * size,
                             st.lod_bias);
      } else {
        lambda = lod + st.lod_bias;
      }
    }
    float r[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    if (!st.seamless) {
      sample_lane<K>(views + cc.face * kMaxLevels, q, st, lambda, cc.s, cc.t, r, texels);
    } else {
      const LevelChoice c = choose_levels(st, lambda, q);
      float a[4] = {};
      seamless_level<K>(views, c.d1, cc.face, c.linear, cc.s, cc.t, a);
      const uint64_t per_level = c.linear ? 4 : 1;
      if (c.two) {
        float bb[4] = {};
        seamless_level<K>(views, c.d2, cc.face, c.linear, cc.s, cc.t, bb);
        float f = c.frac;
        if constexpr (K::hardware) f = static_cast<float>(quantize_weight(f)) * (1.0f / 256.0f);
        for (int ch = 0; ch < K::NC; ++ch) r[ch] = (1.0f - f) * a[ch] + f * bb[ch];
        texels += 2 * per_level;
      } else {
        for (int ch = 0; ch < K::NC; ++ch) r[ch] = a[ch];
        texels += per_level;
      }
    }
    for (int c = 0; c < 4; ++c) out[c * n + i] = r[c];
  }
}

// ---- dispatch ---------------------------------------------------------------------------------

template <template <class> class Run, class... Args>
void dispatch(Format f, Precision p, bool srgb, Args&&... args) {
  const bool hw = p == Precision::Hardware;
  const bool s8 = srgb && bytes_per_channel(f) == 1;
#define CGT_CASE(F)                                                                           \
  case Format::F:                                                                             \
    if (hw) {                                                                                 \
      if (s8) Run<FilterKernel<Format::F, true, true>>::go(std::forward<Args>(args)...);            \
      else Run<FilterKernel<Format::F, true, false>>::go(std::forward<Args>(args)...);              \
    } else {                                                                                  \
      if (s8) Run<FilterKernel<Format::F, false, true>>::go(std::forward<Args>(args)...);           \
      else Run<FilterKernel<Format::F, false, false>>::go(std::forward<Args>(args)...);             \
    }                                                                                         \
    return;
  switch (f) {
    CGT_CASE(R8)
    CGT_CASE(RG8)
    CGT_CASE(RGB8)
    CGT_CASE(RGBA8)
    CGT_CASE(RGB16)
    CGT_CASE(RGBA16)
    CGT_CASE(R32F)
    CGT_CASE(RGB32F)
    CGT_CASE(RGBA32F)
  }
#undef CGT_CASE
}

template <class K> struct Run2D {
  template <class... A> static void go(A&&... a) { sample2D_impl<K>(std::forward<A>(a)...); }
};
template <class K> struct RunCube {
  template <class... A> static void go(A&&... a) { sampleCube_impl<K>(std::forward<A>(a)...); }
};

void fill_constant(float* out, int n, float r, float g, float b, float a) {
  std::fill(out, out + n, r);
  std::fill(out + n, out + 2 * n, g);
  std::fill(out + 2 * n, out + 3 * n, b);
  std::fill(out + 3 * n, out + 4 * n, a);
}

/// lane_lambdas with LaneDerivatives for m <= 16 lanes at once: per lane the same operations as
/// quad_lambda (fast::lane_lambda16).
void lane_lambdas16(const LaneDerivatives& d, int base, int m, float w0, float h0, float bias, float* lam) {
  alignas(64) float a[4][kW] = {}, l[kW];
  const float* rows[4] = {d.dsdx + base, d.dtdx + base, d.dsdy + base, d.dtdy + base};
  for (int k = 0; k < 4; ++k) std::memcpy(a[k], rows[k], sizeof(float) * static_cast<size_t>(m));
  const vf dudx = vf(a[0], stdx::vector_aligned) * w0, dvdx = vf(a[1], stdx::vector_aligned) * h0;
  const vf dudy = vf(a[2], stdx::vector_aligned) * w0, dvdy = vf(a[3], stdx::vector_aligned) * h0;
  fast::lane_lambda16(dudx, dvdx, dudy, dvdy, bias).copy_to(l, stdx::vector_aligned);
  std::memcpy(lam, l, sizeof(float) * static_cast<size_t>(m));
}

/// What each of 16 lanes samples (from choose_levels), and the texel count.
struct FastLanes {
  alignas(64) float s[kW], t[kW], frac[kW], lin[kW], two[kW];
  alignas(64) int32_t slot1[kW], slot2[kW];
  bool any_lin = false, any_near = false, any_two = false;
  bool uniform_slot1 = true, uniform_slot2 = true;  ///< every lane samples the same slot
  bool uniform_level1 = true, uniform_level2 = true;  ///< every lane samples the same level

  /// Lane i (< m) samples slot slot_base[i] + level (2D: base 0; cube: face * kMaxLevels). Lanes
  /// of a quad share their lambda, so choose_levels runs once per run of equal lambdas, and once
  /// when every lane has the same lambda (the usual case under magnification, where quad_lambda
  /// gives 0) or there is no level of detail (lam == nullptr: lambda 0 for every lane).
  void choose(const SamplerState& st, const float* lam, const int32_t* slot_base, int q, int m, uint64_t& texels) {
    for (int i = m; i < kW; ++i) s[i] = t[i] = 0.0f;  // padding lanes: as lane 0, coordinate 0
    bool same = true;
    if (lam != nullptr)
      for (int i = 1; i < m; ++i) same = same && lam[i] == lam[0];  // equal values: the same choice
    if (same) {
      const LevelChoice c = choose_levels(st, lam == nullptr ? 0.0f : lam[0], q);
      std::fill(frac, frac + kW, c.frac);
      std::fill(lin, lin + kW, c.linear ? 1.0f : 0.0f);
      std::fill(two, two + kW, c.two ? 1.0f : 0.0f);
      const int d2 = c.two ? c.d2 : c.d1;
      for (int i = 0; i < kW; ++i) {
        const int32_t b = i < m ? slot_base[i] : slot_base[0];
        slot1[i] = b + c.d1;
        slot2[i] = b + d2;
      }
      any_lin = c.linear, any_near = !c.linear, any_two = c.two;
      uniform_level1 = uniform_level2 = true;
      texels += static_cast<uint64_t>(m) * (c.linear ? 4u : 1u) * (c.two ? 2u : 1u);
    } else {
      choose_lanes(st, lam, slot_base, q, m, texels);
    }
    uniform_slot1 = uniform_slot2 = true;
    for (int i = 1; i < kW; ++i) {
      uniform_slot1 = uniform_slot1 && slot1[i] == slot1[0];
      uniform_slot2 = uniform_slot2 && slot2[i] == slot2[0];
    }
  }

  /// The integer part of 0 <= v < 2^31 (stdx::floor and ceil trip GCC 12's -Wmaybe-uninitialized).
  static vf trunc_small(vf v) { return stdx::static_simd_cast<vf>(stdx::static_simd_cast<vi>(v)); }

  /// choose_levels for lanes 0 … m − 1 at once (lanes m … 15 as lane 0): per lane the same
  /// comparisons and operations as choose_levels, the levels as exact small floats.
  void choose_lanes(const SamplerState& st, const float* lam, const int32_t* slot_base, int q, int m,
                    uint64_t& texels) {
    alignas(64) float lv[kW], idx[kW];
    alignas(64) int32_t sb[kW];
    for (int i = 0; i < kW; ++i) {
      lv[i] = lam[i < m ? i : 0];
      sb[i] = slot_base[i < m ? i : 0];
      idx[i] = static_cast<float>(i);
    }
    const vf l(lv, stdx::vector_aligned);
    const auto mag = !(l > 0.0f);  // magnification: lambda <= 0 or NaN
    const Filter f = st.min_filter;
    vf vlin = filter_is_linear(f) ? 1.0f : 0.0f, vtwo = 0.0f, d1 = 0.0f, d2 = 0.0f, fr = 0.0f;
    where(mag, vlin) = filter_is_linear(st.mag_filter) ? 1.0f : 0.0f;
    if (!(f == Filter::Nearest || f == Filter::Linear || q == 0)) {
      const float fq = static_cast<float>(q);
      vf lc = l;  // std::min(lambda, 64.0f) where minified (1 elsewhere: not used there)
      where(vf(64.0f) < lc, lc) = 64.0f;
      where(mag, lc) = 1.0f;
      if (f == Filter::NearestMipmapNearest || f == Filter::LinearMipmapNearest) {
        const vf y = lc + 0.5f;
        vf d = trunc_small(y) - 1.0f;  // int(ceil(lambda + 0.5)) − 1, exact
        where(d + 1.0f < y, d) += 1.0f;
        where(lc <= 0.5f, d) = 0.0f;
        where(d > fq, d) = fq;
        d1 = d2 = d;
      } else {
        const vf fl = trunc_small(lc);  // floor: lc > 0
        const auto top = lc >= fq;
        d1 = fl, d2 = fl + 1.0f, fr = lc - fl, vtwo = 1.0f;
        where(top, d1) = fq;
        where(top, d2) = fq;
        where(top, fr) = 0.0f;
        where(top, vtwo) = 0.0f;
      }
      where(mag, d1) = 0.0f;
      where(mag, d2) = 0.0f;
      where(mag, fr) = 0.0f;
      where(mag, vtwo) = 0.0f;
    }
    const vi b(sb, stdx::vector_aligned);
    (b + stdx::static_simd_cast<vi>(d1)).copy_to(slot1, stdx::vector_aligned);
    (b + stdx::static_simd_cast<vi>(d2)).copy_to(slot2, stdx::vector_aligned);  // d2 is d1 for one level
    fr.copy_to(frac, stdx::vector_aligned);
    vlin.copy_to(lin, stdx::vector_aligned);
    vtwo.copy_to(two, stdx::vector_aligned);
    // Lanes 0 … m − 1 decide the flags and the count.
    const auto valid = vf(idx, stdx::vector_aligned) < static_cast<float>(m);
    any_lin = stdx::any_of(vlin != 0.0f && valid);
    any_near = stdx::any_of(vlin == 0.0f && valid);
    any_two = stdx::any_of(vtwo != 0.0f && valid);
    uniform_level1 = stdx::all_of(d1 == d1[0] || !valid);
    uniform_level2 = stdx::all_of(d2 == d2[0] || !valid);
    vf per = (1.0f + 3.0f * vlin) * (1.0f + vtwo);  // texels: 4 or 1 per level, 1 or 2 levels
    where(!valid, per) = 0.0f;
    texels += static_cast<uint64_t>(stdx::reduce(per));
  }
};

template <int NC, bool kHw, Wrap WS, Wrap WT>
CGT_INLINE void fast_level(const int32_t* tex, const PackedLevels& T, const FastLanes& L, const int32_t* slot,
                           bool uniform_slot, bool uniform_size, FastAcc<kHw> (&r)[4]) {
  const SlotInfo info(T, slot, uniform_slot, uniform_size);
  const vf s = vf(L.s, stdx::vector_aligned), t = vf(L.t, stdx::vector_aligned);
  if (!L.any_near) {
    fast_pass<NC, kHw, WS, WT, true>(tex, info, s, t, r);
  } else if (!L.any_lin) {
    fast_pass<NC, kHw, WS, WT, false>(tex, info, s, t, r);
  } else {
    FastAcc<kHw> r2[4];
    fast_pass<NC, kHw, WS, WT, true>(tex, info, s, t, r);
    fast_pass<NC, kHw, WS, WT, false>(tex, info, s, t, r2);
    const auto near = vf(L.lin, stdx::vector_aligned) == 0.0f;
    for (int c = 0; c < NC; ++c) {
      if constexpr (kHw) {
        alignas(64) uint32_t a[kW], b[kW];
        r[c].copy_to(a, stdx::vector_aligned);
        r2[c].copy_to(b, stdx::vector_aligned);
        for (int i = 0; i < kW; ++i) a[i] = L.lin[i] != 0.0f ? a[i] : b[i];
        r[c] = vu(a, stdx::vector_aligned);
      } else {
        where(near, r[c]) = r2[c];
      }
    }
  }
}

/// Store lanes 0 … m−1 of v at p.
CGT_INLINE void store_lanes(vf v, float* p, int m) {
  if (m == kW) {
    v.copy_to(p, stdx::element_aligned);
  } else {
    alignas(64) float tmp[kW];
    v.copy_to(tmp, stdx::vector_aligned);
    std::memcpy(p, tmp, sizeof(float) * static_cast<size_t>(m));
  }
}

/// Hardware codes to float: code / scale through double, as the scalar path (a plain loop: the
/// simd double conversions trip GCC 12's -Wuninitialized inside the intrinsic headers).
CGT_INLINE vf hw_to_float(vu a, double scale) {
  alignas(64) uint32_t v[kW];
  alignas(64) float r[kW];
  a.copy_to(v, stdx::vector_aligned);
  for (int i = 0; i < kW; ++i) r[i] = static_cast<float>(static_cast<double>(v[i]) / scale);
  return vf(r, stdx::vector_aligned);
}
/// One level's codes (8.16 fixed point) to float.
CGT_INLINE vf hw_one(vu a) { return hw_to_float(a, 255.0 * 65536.0); }

/// Sample the 16 lanes of L and write lanes 0 … m−1 to out[c * n + base + i].
// flatten: GCC 12 leaves the fixed_size simd operators' internal lambdas out of line otherwise.
// Not under the sanitizers: flattened and instrumented, these functions take tens of minutes to
// compile, and inlining changes no result (no contraction, no fast-math).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CGT_FLATTEN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define CGT_FLATTEN
#endif
#endif
#ifndef CGT_FLATTEN
#define CGT_FLATTEN [[gnu::flatten]]
#endif

template <int NC, bool kHw, Wrap WS, Wrap WT>
CGT_FLATTEN void fast_chunk(const int32_t* tex, const PackedLevels& T, const FastLanes& L, bool same_size_slots, float* out,
                int n, int base, int m) {
  FastAcc<kHw> A[4], B[4];
  vf res[4];
  fast_level<NC, kHw, WS, WT>(tex, T, L, L.slot1, L.uniform_slot1, L.uniform_slot1 || (same_size_slots && L.uniform_level1), A);
  if (L.any_two) {
    fast_level<NC, kHw, WS, WT>(tex, T, L, L.slot2, L.uniform_slot2, L.uniform_slot2 || (same_size_slots && L.uniform_level2), B);
    const vf f = vf(L.frac, stdx::vector_aligned);
    const auto one_level = vf(L.two, stdx::vector_aligned) == 0.0f;
    for (int c = 0; c < NC; ++c) {
      if constexpr (kHw) {
        const vu f1 = stdx::static_simd_cast<vu>(stdx::static_simd_cast<vi>(f * 256.0f + 0.5f)), f0 = 256u - f1;
        res[c] = hw_to_float(A[c] * f0 + B[c] * f1, 255.0 * 16777216.0);
        where(one_level, res[c]) = hw_one(A[c]);
      } else {
        res[c] = (1.0f - f) * A[c] + f * B[c];
        where(one_level, res[c]) = A[c];
      }
    }
  } else {
    for (int c = 0; c < NC; ++c) {
      if constexpr (kHw) res[c] = hw_one(A[c]);
      else res[c] = A[c];
    }
  }
  for (int c = 0; c < NC; ++c) store_lanes(res[c], out + c * n + base, m);
  if constexpr (NC == 3) std::fill(out + 3 * n + base, out + 3 * n + base + m, 1.0f);
}

/// Level 0 with the mag filter for 16 lanes (lanes m … 15 padding), written to out as fast_chunk
/// does: what fast_chunk gives when FastLanes::choose chose lambda 0 for every lane, without the
/// per-lane arrays. kInUnit as fast_pass.
template <int NC, bool kHw, Wrap WS, Wrap WT, bool kInUnit = false>
CGT_FLATTEN void level0_chunk(const int32_t* tex, const SlotInfo& info, vf s, vf t, bool lin, float* out, int n,
                             int base, int m) {
  FastAcc<kHw> r[4];
  if (lin) fast_pass<NC, kHw, WS, WT, true, kInUnit>(tex, info, s, t, r);
  else fast_pass<NC, kHw, WS, WT, false, kInUnit>(tex, info, s, t, r);
  for (int c = 0; c < NC; ++c) {
    if constexpr (kHw) store_lanes(hw_one(r[c]), out + c * n + base, m);
    else store_lanes(r[c], out + c * n + base, m);
  }
  if constexpr (NC == 3) std::fill(out + 3 * n + base, out + 3 * n + base + m, 1.0f);
}

template <int NC, bool kHw, Wrap WS, Wrap WT>
void sample2D_fast(const Texture2D& tex, const SamplerState& st, const float* s, const float* t, int n, float* out,
                   float lod, const LaneDerivatives* d, uint64_t& texels) {
  const PackedLevels& T = tex.packed_levels();
  const int nl = std::min(tex.levels(), kMaxLevels);
  const int q = nl - 1;
  const bool lod_needed = needs_lod(st, nl);
  const auto* tx = reinterpret_cast<const int32_t*>(tex.packed().data());
  alignas(64) float lam[kW];
  alignas(64) const int32_t zero[kW] = {};
  // Level 0 under the mag filter: lambda 0, choose_levels' magnification (no bias, no LOD at all,
  // or quads_magnified).
  const SlotInfo level0(T, vi(T.off[0]), 0);
  const bool lin0 = filter_is_linear(st.mag_filter);
  const bool quad_lod = lod_needed && n % 4 == 0 && d == nullptr;
  FastLanes L;
  for (int base = 0; base < n; base += kW) {
    const int m = std::min(kW, n - base);
    if (m == kW && (!lod_needed || (quad_lod && st.lod_bias == 0.0f && quads_magnified(s + base, t + base, T.fw[0], T.fh[0])))) {
      level0_chunk<NC, kHw, WS, WT>(tx, level0, vload(s + base), vload(t + base), lin0, out, n, base, m);
      texels += static_cast<uint64_t>(m) * (lin0 ? 4u : 1u);
      continue;
    }
    if (lod_needed) {
      if (d != nullptr) lane_lambdas16(*d, base, m, T.fw[0], T.fh[0], st.lod_bias, lam);
      else if (n % 4 == 0) lane_lambdas(s + base, t + base, m, T.fw[0], T.fh[0], lod, st.lod_bias, lam);
      else std::fill(lam, lam + m, lod + st.lod_bias);
    }
    std::memcpy(L.s, s + base, sizeof(float) * static_cast<size_t>(m));
    std::memcpy(L.t, t + base, sizeof(float) * static_cast<size_t>(m));
    L.choose(st, lod_needed ? lam : nullptr, zero, q, m, texels);
    fast_chunk<NC, kHw, WS, WT>(tx, T, L, false, out, n, base, m);
  }
}

CGT_INLINE void vselect_face(vf x, vf y, vf z, int32_t* face_base, float* s, float* t) {
  vi face;
  vf fs, ft;
  fast::vselect_face(x, y, z, face, fs, ft);
  (face * kMaxLevels).copy_to(face_base, stdx::vector_aligned);
  fs.copy_to(s, stdx::vector_aligned);
  ft.copy_to(t, stdx::vector_aligned);
}

/// lanes 0 … m−1 of the vectors at x + base, y + base, z + base; padding lanes the zero vector
/// (the +Z centre).
CGT_INLINE void load_direction(const float* x, const float* y, const float* z, int base, int m, vf& vx, vf& vy,
                               vf& vz) {
  if (m == kW) {
    vx = vload(x + base), vy = vload(y + base), vz = vload(z + base);
    return;
  }
  alignas(64) float px[kW] = {}, py[kW] = {}, pz[kW] = {};
  std::memcpy(px, x + base, sizeof(float) * static_cast<size_t>(m));
  std::memcpy(py, y + base, sizeof(float) * static_cast<size_t>(m));
  std::memcpy(pz, z + base, sizeof(float) * static_cast<size_t>(m));
  vx = vf(px, stdx::vector_aligned), vy = vf(py, stdx::vector_aligned), vz = vf(pz, stdx::vector_aligned);
}

/// A cube lookup without level of detail (needs_lod false: one level, or no mip selection and the
/// same texel filter for min and mag), the normalization cube map's case. Every lane samples level
/// 0 with the mag filter, which is what FastLanes::choose gives for lambda 0, so nothing is chosen
/// per lane; a lane's texel offset is its face's (all faces' levels have one size), from
/// PackedLevels::face0.
template <int NC, bool kHw, Wrap WS, Wrap WT>
CGT_FLATTEN void sampleCube_level0(const TextureCube& cube, const SamplerState& st, const float* x, const float* y,
                                   const float* z, int n, float* out, uint64_t& texels) {
  const PackedLevels& T = cube.packed_levels();
  const auto* tx = reinterpret_cast<const int32_t*>(cube.packed().data());
  const bool lin = filter_is_linear(st.mag_filter);
  for (int base = 0; base < n; base += kW) {
    const int m = std::min(kW, n - base);
    vf vx, vy, vz, s, t;
    vi face;
    load_direction(x, y, z, base, m, vx, vy, vz);
    fast::vselect_face(vx, vy, vz, face, s, t);
    const SlotInfo info(T, fast::vface_offsets(T, face), 0);
    // vselect_face's s and t lie in [0, 1]: |sc|, |tc| <= |ma|, and NaN, 0 and inf/inf give 0.5.
    level0_chunk<NC, kHw, WS, WT, true>(tx, info, s, t, lin, out, n, base, m);
  }
  texels += static_cast<uint64_t>(n) * (lin ? 4u : 1u);
}

template <int NC, bool kHw, Wrap WS, Wrap WT>
CGT_FLATTEN void sampleCube_fast(const TextureCube& cube, const SamplerState& st, const float* x, const float* y, const float* z,
                     int n, float* out, float lod, uint64_t& texels) {
  const PackedLevels& T = cube.packed_levels();
  const int nl = std::min(cube.face(0).levels(), kMaxLevels);
  const int q = nl - 1;
  const float size = static_cast<float>(cube.size());
  const bool lod_needed = needs_lod(st, nl);
  if (!lod_needed) {
    sampleCube_level0<NC, kHw, WS, WT>(cube, st, x, y, z, n, out, texels);
    return;
  }
  const auto* tx = reinterpret_cast<const int32_t*>(cube.packed().data());
  alignas(64) float lam[kW];
  alignas(64) int32_t face_base[kW];
  FastLanes L;
  for (int base = 0; base < n; base += kW) {
    const int m = std::min(kW, n - base);
    vf vx, vy, vz;
    load_direction(x, y, z, base, m, vx, vy, vz);
    vselect_face(vx, vy, vz, face_base, L.s, L.t);
    if (lod_needed) {
      if (n % 4 == 0) {
        for (int b = 0; b < m; b += 4) {
          const int f0 = face_base[b] / kMaxLevels;
          float s1, t1, s2, t2;
          project_on_face(f0, x[base + b + 1], y[base + b + 1], z[base + b + 1], s1, t1);
          project_on_face(f0, x[base + b + 2], y[base + b + 2], z[base + b + 2], s2, t2);
          const float l = quad_lambda((s1 - L.s[b]) * size, (t1 - L.t[b]) * size, (s2 - L.s[b]) * size,
                                      (t2 - L.t[b]) * size, st.lod_bias);
          lam[b] = lam[b + 1] = lam[b + 2] = lam[b + 3] = l;
        }
      } else {
        std::fill(lam, lam + m, lod + st.lod_bias);
      }
    }
    L.choose(st, lod_needed ? lam : nullptr, face_base, q, m, texels);
    fast_chunk<NC, kHw, WS, WT>(tx, T, L, true, out, n, base, m);  // a cube's faces share each level's size
  }
}

/// The fast path's conditions on a texture (all levels) and the sampler state.
bool fast_ok(const std::vector<uint32_t>& packed, const PackedLevels& levels, const SamplerState& st) {
  if (st.srgb || packed.empty()) return false;
  for (Wrap w : {st.wrap_s, st.wrap_t})
    if (w != Wrap::Repeat && w != Wrap::ClampToEdge) return false;
  return levels.pow2 || (st.wrap_s != Wrap::Repeat && st.wrap_t != Wrap::Repeat);
}

template <template <int, bool, Wrap, Wrap> class Run, class... Args>
void fast_dispatch(int nc, bool hw, Wrap ws, Wrap wt, Args&&... args) {
  const int key = (nc == 4 ? 8 : 0) | (hw ? 4 : 0) | (ws == Wrap::Repeat ? 2 : 0) | (wt == Wrap::Repeat ? 1 : 0);
  constexpr Wrap R = Wrap::Repeat, C = Wrap::ClampToEdge;
  switch (key) {
#define CGT_FAST(K, NC, HW, WS, WT) \
  case K: Run<NC, HW, WS, WT>::go(std::forward<Args>(args)...); return;
    CGT_FAST(0, 3, false, C, C) CGT_FAST(1, 3, false, C, R) CGT_FAST(2, 3, false, R, C) CGT_FAST(3, 3, false, R, R)
    CGT_FAST(4, 3, true, C, C) CGT_FAST(5, 3, true, C, R) CGT_FAST(6, 3, true, R, C) CGT_FAST(7, 3, true, R, R)
    CGT_FAST(8, 4, false, C, C) CGT_FAST(9, 4, false, C, R) CGT_FAST(10, 4, false, R, C) CGT_FAST(11, 4, false, R, R)
    CGT_FAST(12, 4, true, C, C) CGT_FAST(13, 4, true, C, R) CGT_FAST(14, 4, true, R, C) CGT_FAST(15, 4, true, R, R)
#undef CGT_FAST
    default: return;
  }
}
template <int NC, bool HW, Wrap WS, Wrap WT> struct Fast2D {
  template <class... A> static void go(A&&... a) { sample2D_fast<NC, HW, WS, WT>(std::forward<A>(a)...); }
};
template <int NC, bool HW, Wrap WS, Wrap WT> struct FastCube {
  template <class... A> static void go(A&&... a) { sampleCube_fast<NC, HW, WS, WT>(std::forward<A>(a)...); }
};

bool fast_applies_2d(const Sampler2D& sampler) {
  return sampler.texture != nullptr && sampler.texture->levels() > 0 &&
         fast_ok(sampler.texture->packed(), sampler.texture->packed_levels(), sampler.state);
}
bool fast_applies_cube(const SamplerCube& sampler) {
  if (sampler.method != NormalizeMethod::CubeMap || sampler.texture == nullptr || sampler.state.seamless) return false;
  if (sampler.texture->face(0).levels() == 0) return false;
  return fast_ok(sampler.texture->packed(), sampler.texture->packed_levels(), sampler.state);
}

}  // namespace

CubeCoord cube_face_coord(float x, float y, float z) { return select_face(x, y, z); }

namespace {
void sample2D_any(const Sampler2D& sampler, const float* s, const float* t, int n, float* out, float lod, bool fast,
                 const LaneDerivatives* d = nullptr) {
  if (n <= 0) return;
  if (sampler.texture == nullptr || sampler.texture->levels() == 0) {
    // An unbound unit samples as GL's incomplete texture: (0, 0, 0, 1).
    fill_constant(out, n, 0.0f, 0.0f, 0.0f, 1.0f);
    count(sampler.unit, n, 0);
    return;
  }
  uint64_t texels = 0;
  if (fast && fast_applies_2d(sampler)) {
    fast_dispatch<Fast2D>(channels(sampler.texture->format()), sampler.state.precision == Precision::Hardware,
                          sampler.state.wrap_s, sampler.state.wrap_t, *sampler.texture, sampler.state, s, t, n, out,
                          lod, d, texels);
  } else {
    dispatch<Run2D>(sampler.texture->format(), sampler.state.precision, sampler.state.srgb, *sampler.texture,
                    sampler.state, s, t, n, out, lod, d, texels);
  }
  count(sampler.unit, n, texels);
}
void sampleCube_any(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n, float* out,
                    float lod, bool fast);
}  // namespace

void sample2D(const Sampler2D& sampler, const float* s, const float* t, int n, float* out, float lod) {
  sample2D_any(sampler, s, t, n, out, lod, true);
}

void sample2D(const Sampler2D& sampler, const float* s, const float* t, const LaneDerivatives& d, int n, float* out) {
  sample2D_any(sampler, s, t, n, out, 0.0f, true, &d);
}

void sampleCube(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n, float* out,
                float lod) {
  sampleCube_any(sampler, x, y, z, n, out, lod, true);
}

namespace detail {
void sample2D_reference(const Sampler2D& sampler, const float* s, const float* t, int n, float* out, float lod) {
  sample2D_any(sampler, s, t, n, out, lod, false);
}
void sample2D_reference(const Sampler2D& sampler, const float* s, const float* t, const LaneDerivatives& d, int n,
                        float* out) {
  sample2D_any(sampler, s, t, n, out, 0.0f, false, &d);
}
void sampleCube_reference(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n,
                          float* out, float lod) {
  sampleCube_any(sampler, x, y, z, n, out, lod, false);
}
bool fast_path_applies(const Sampler2D& sampler) { return fast_applies_2d(sampler); }
bool fast_path_applies(const SamplerCube& sampler) { return fast_applies_cube(sampler); }
}  // namespace detail

void sampleCube(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n, float* out) {
  sampleCube(sampler, x, y, z, n, out, 0.0f);
}

bool reads_quad(const SamplerCube& sampler) {
  if (sampler.method != NormalizeMethod::CubeMap || sampler.texture == nullptr) return false;
  const int levels = sampler.texture->face(0).levels();
  return levels > 0 && fast::needs_lod(sampler.state, std::min(levels, fast::kMaxLevels));
}

namespace {
/// NormalizeMethod::Math with MathNormalize::Float, range-compressed: v * (1 / sqrt(dot(v, v))),
/// the zero vector giving 0. 16 lanes at a time, the same operations as the scalar tail.
void math_normalize_float(const float* x, const float* y, const float* z, int n, float* out) {
  int i = 0;
  for (; i + kW <= n; i += kW) {
    vf rgba[4];
    math_normalize16(vload(x + i), vload(y + i), vload(z + i), rgba);
    for (int c = 0; c < 4; ++c) rgba[c].copy_to(out + c * n + i, stdx::element_aligned);
  }
  for (; i < n; ++i) {
    const float d = x[i] * x[i] + y[i] * y[i] + z[i] * z[i];
    float nx = 0.0f, ny = 0.0f, nz = 0.0f;
    if (d != 0.0f) {
      const float inv = 1.0f / std::sqrt(d);
      nx = x[i] * inv, ny = y[i] * inv, nz = z[i] * inv;
    }
    out[i] = 0.5f * nx + 0.5f;
    out[n + i] = 0.5f * ny + 0.5f;
    out[2 * n + i] = 0.5f * nz + 0.5f;
    out[3 * n + i] = 1.0f;
  }
}

void sampleCube_any(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n, float* out,
                    float lod, bool fast) {
  if (n <= 0) return;
  switch (sampler.method) {
    case NormalizeMethod::CubeMap: {
      if (sampler.texture == nullptr || sampler.texture->face(0).levels() == 0) {
        fill_constant(out, n, 0.0f, 0.0f, 0.0f, 1.0f);
        count(sampler.unit, n, 0);
        return;
      }
      uint64_t texels = 0;
      if (fast && fast_applies_cube(sampler)) {
        fast_dispatch<FastCube>(channels(sampler.texture->format()), sampler.state.precision == Precision::Hardware,
                                sampler.state.wrap_s, sampler.state.wrap_t, *sampler.texture, sampler.state, x, y, z,
                                n, out, lod, texels);
      } else {
        dispatch<RunCube>(sampler.texture->format(), sampler.state.precision, sampler.state.srgb, *sampler.texture,
                          sampler.state, x, y, z, n, out, lod, texels);
      }
      if (sampler.renormalize) {
        // expand (n = 2 (c − 0.5)), normalize as Math does (zero stays zero), range-compress.
        for (int i = 0; i < n; ++i) {
          const float ex = 2.0f * (out[i] - 0.5f), ey = 2.0f * (out[n + i] - 0.5f), ez = 2.0f * (out[2 * n + i] - 0.5f);
          const float d = ex * ex + ey * ey + ez * ez;
          const float inv = d != 0.0f ? 1.0f / std::sqrt(d) : 0.0f;
          out[i] = 0.5f * (ex * inv) + 0.5f;
          out[n + i] = 0.5f * (ey * inv) + 0.5f;
          out[2 * n + i] = 0.5f * (ez * inv) + 0.5f;
        }
      }
      count(sampler.unit, n, texels);
      return;
    }
    case NormalizeMethod::Math:
      if (sampler.math != 0 && sampler.math <= static_cast<uint8_t>(MathNormalize::None)) {
        // The profiler's other math normalizations (textures/normalizers.h), range-compressed.
        normalize_batch_rgba(static_cast<MathNormalize>(sampler.math), x, y, z, n, out);  // 16 lanes at a time
        break;
      }
      math_normalize_float(x, y, z, n, out);
      break;
    case NormalizeMethod::Reference:
      for (int i = 0; i < n; ++i) {
        const double dx = x[i], dy = y[i], dz = z[i];
        const double d = dx * dx + dy * dy + dz * dz;
        double nx = 0.0, ny = 0.0, nz = 0.0;
        if (d != 0.0) {
          const double len = std::sqrt(d);
          nx = dx / len, ny = dy / len, nz = dz / len;
        }
        out[i] = static_cast<float>(0.5 * nx + 0.5);
        out[n + i] = static_cast<float>(0.5 * ny + 0.5);
        out[2 * n + i] = static_cast<float>(0.5 * nz + 0.5);
        out[3 * n + i] = 1.0f;
      }
      break;
    case NormalizeMethod::None:
      for (int i = 0; i < n; ++i) {
        out[i] = 0.5f * x[i] + 0.5f;
        out[n + i] = 0.5f * y[i] + 0.5f;
        out[2 * n + i] = 0.5f * z[i] + 0.5f;
        out[3 * n + i] = 1.0f;
      }
      break;
  }
  count(sampler.unit, n, 0);
}
}  // namespace

// ---- names ------------------------------------------------------------------------------------

namespace {
using detail::name_of;
using detail::parse_in;
constexpr std::string_view kFilterNames[] = {"nearest",
                                             "linear",
                                             "nearest_mipmap_nearest",
                                             "linear_mipmap_nearest",
                                             "nearest_mipmap_linear",
                                             "linear_mipmap_linear"};
constexpr std::string_view kWrapNames[] = {"repeat", "clamp_to_edge", "mirrored_repeat"};
constexpr std::string_view kPrecisionNames[] = {"exact", "hardware"};
constexpr std::string_view kMethodNames[] = {"cubemap", "math", "reference", "none"};
}  // namespace

std::string_view to_string(Filter e) { return name_of(kFilterNames, e); }
std::string_view to_string(Wrap e) { return name_of(kWrapNames, e); }
std::string_view to_string(Precision e) { return name_of(kPrecisionNames, e); }
std::string_view to_string(NormalizeMethod e) { return name_of(kMethodNames, e); }
bool parse(std::string_view s, Filter& e) { return parse_in(kFilterNames, s, e); }
bool parse(std::string_view s, Wrap& e) { return parse_in(kWrapNames, s, e); }
bool parse(std::string_view s, Precision& e) { return parse_in(kPrecisionNames, s, e); }
bool parse(std::string_view s, NormalizeMethod& e) { return parse_in(kMethodNames, s, e); }

}  // namespace tex
