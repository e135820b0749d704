// The inline 16-lane lookups (textures/sampler_fast.h, called by cg::tex2D / cg::texCUBE on
// SimdLanes<16>) against the call they stand in for: where they apply, the same bits and the same
// counts (lookups and texel fetches) as tex::sample2D / tex::sampleCube on the same 16 lanes;
// where they do not, nothing done, so that the caller's call answers. They must apply to the
// Chapter 8 scenes' lookups (a magnified mipmapped RGB8 normal map, the normalization cube map,
// math normalize): otherwise the scenes silently lose their fast path.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/counters.h"
#include "textures/normalizers.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler_fast.h"
#include "textures/sampler_reference.h"
#include "textures/texture.h"

namespace {

using tex::Filter;
using tex::Precision;
using tex::Wrap;
using tex::simd16::kW;
using tex::simd16::vf;

constexpr int kUnit = 5;

struct Counts {
  uint64_t calls, texels;
};
Counts counts() {
  const auto& c = cgp::thread_texture_counters();
  return {c.calls[kUnit], c.texels[kUnit]};
}

vf load(const float* p) { return vf(p, std::experimental::element_aligned); }

/// The inline lookup's r against the call's want (4 channels of kW floats), bit for bit, and the
/// counts each added (c0 before the inline lookup, c1 between, c2 after the call); `lane(i)`
/// describes lane i's input.
template <class Lane>
void expect_same(const vf (&r)[4], const float* want, const Counts& c0, const Counts& c1, const Counts& c2,
                 Lane lane) {
  EXPECT_EQ(c1.calls - c0.calls, c2.calls - c1.calls);
  EXPECT_EQ(c1.texels - c0.texels, c2.texels - c1.texels);
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < kW; ++i) {
      const float got = r[c][i];
      if (std::memcmp(&got, &want[c * kW + i], 4) != 0) {
        ADD_FAILURE() << "channel " << c << " lane " << i << ": inline " << got << ", call " << want[c * kW + i]
                      << " (" << lane(i) << ")";
        return;
      }
    }
}

/// Whether the inline lookup answered; if it did, its bits and counts equal the call's.
bool check_2d(const tex::Sampler2D& smp, const float* s, const float* t) {
  vf r[4];
  const Counts c0 = counts();
  const bool taken = tex::fast::sample2D_inline(smp, load(s), load(t), nullptr, r);
  const Counts c1 = counts();
  if (!taken) {
    EXPECT_EQ(c1.calls, c0.calls) << "declined, yet counted";
    return false;
  }
  alignas(64) float want[4 * kW];
  tex::sample2D(smp, s, t, kW, want);
  expect_same(r, want, c0, c1, counts(), [&](int i) {
    std::ostringstream o;
    o << "s " << s[i] << ", t " << t[i];
    return o.str();
  });
  return true;
}

/// The same 16 lookups as lanes of single pixels in shuffled order (cg::PixelLanes), each with
/// its quad's differences: every lane the bits of its quad's lookup, from the call (fast and
/// reference paths) and from the inline lookup, which applies exactly where it does to the quads.
void check_2d_pixels(const tex::Sampler2D& smp, const float* s, const float* t, bool quads_inline, std::mt19937& rng) {
  int perm[kW];
  for (int i = 0; i < kW; ++i) perm[i] = i;
  std::shuffle(perm, perm + kW, rng);
  alignas(64) float ps[kW], pt[kW], d[4][kW];
  for (int i = 0; i < kW; ++i) {
    const int k = perm[i], q = k & ~3;
    ps[i] = s[k], pt[i] = t[k];
    d[0][i] = s[q + 1] - s[q], d[1][i] = t[q + 1] - t[q], d[2][i] = s[q + 2] - s[q], d[3][i] = t[q + 2] - t[q];
  }
  const tex::LaneDerivatives ld{d[0], d[1], d[2], d[3]};
  alignas(64) float want[4 * kW], got[4 * kW], ref_q[4 * kW], ref_p[4 * kW];
  tex::sample2D(smp, s, t, kW, want);
  tex::sample2D(smp, ps, pt, ld, kW, got);
  tex::detail::sample2D_reference(smp, s, t, kW, ref_q);
  tex::detail::sample2D_reference(smp, ps, pt, ld, kW, ref_p);
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < kW; ++i) {
      const size_t a = static_cast<size_t>(c * kW + perm[i]), b = static_cast<size_t>(c * kW + i);
      ASSERT_EQ(std::memcmp(&got[b], &want[a], 4), 0) << "call, channel " << c << " lane " << i;
      ASSERT_EQ(std::memcmp(&ref_p[b], &ref_q[a], 4), 0) << "reference, channel " << c << " lane " << i;
    }
  vf r[4];
  const bool taken = tex::fast::sample2D_inline(smp, load(ps), load(pt), &ld, r);
  ASSERT_EQ(taken, quads_inline);
  if (!taken) return;
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < kW; ++i) {
      const float v = r[c][i];
      ASSERT_EQ(std::memcmp(&v, &want[c * kW + perm[i]], 4), 0) << "inline, channel " << c << " lane " << i;
    }
}

bool check_cube(const tex::SamplerCube& smp, const float* x, const float* y, const float* z) {
  vf r[4];
  const Counts c0 = counts();
  const bool taken = tex::fast::sampleCube_inline(smp, load(x), load(y), load(z), r);
  const Counts c1 = counts();
  if (!taken) {
    EXPECT_EQ(c1.calls, c0.calls) << "declined, yet counted";
    return false;
  }
  alignas(64) float want[4 * kW];
  tex::sampleCube(smp, x, y, z, kW, want);
  expect_same(r, want, c0, c1, counts(), [&](int i) {
    std::ostringstream o;
    o << x[i] << ", " << y[i] << ", " << z[i];
    return o.str();
  });
  return true;
}

/// 4 quads at random places; quad q's pixels `step[q]` (in texture coordinates) apart, so rho =
/// step * size: magnified below 1 / size. One lane in 8 of the wild batches is a special value.
void quads(std::mt19937& rng, const float (&step)[4], bool wild, float (&s)[kW], float (&t)[kW]) {
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  const float special[] = {0.0f, -0.0f, 1.0f, 1e7f, -1e30f, std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(), 0.5f / 64, 63.5f / 64, 4e18f};
  for (int q = 0; q < kW; q += 4) {
    const float s0 = u(rng), t0 = u(rng);
    s[q] = s0, t[q] = t0;
    const float d = step[q / 4];
    s[q + 1] = s0 + d, t[q + 1] = t0;
    s[q + 2] = s0, t[q + 2] = t0 + d;
    s[q + 3] = s0 + d, t[q + 3] = t0 + d;
  }
  if (wild)
    for (int i = 0; i < kW; ++i)
      if (rng() % 8 == 0) (rng() % 2 ? s[i] : t[i]) = special[rng() % (sizeof(special) / sizeof(float))];
}
/// The same with one step for the 4 quads.
void quads(std::mt19937& rng, float step, bool wild, float (&s)[kW], float (&t)[kW]) {
  const float steps[4] = {step, step, step, step};
  quads(rng, steps, wild, s, t);
}

tex::Texture2D random_texture(std::mt19937& rng, tex::Format f, int w, int h, bool mips) {
  std::vector<uint8_t> d(static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(tex::bytes_per_texel(f)));
  for (auto& b : d) b = static_cast<uint8_t>(rng());
  tex::Texture2D t(f, w, h, d);
  if (mips) t.generate_mipmaps();
  return t;
}

const Filter kFilters[] = {Filter::Nearest, Filter::Linear, Filter::NearestMipmapNearest, Filter::LinearMipmapNearest,
                           Filter::NearestMipmapLinear, Filter::LinearMipmapLinear};

TEST(SamplerInline, Matches2DCallWhereItApplies) {
  std::mt19937 rng(31);
  std::vector<tex::Texture2D> texs;
  texs.push_back(tex::make_normal_map(tex::brick_height_field(128), {}, tex::Format::RGB8));  // the scenes' map
  texs.push_back(random_texture(rng, tex::Format::RGBA8, 32, 16, true));
  texs.push_back(random_texture(rng, tex::Format::RGB8, 24, 12, true));   // non-power-of-two
  texs.push_back(random_texture(rng, tex::Format::RGB8, 64, 64, false));  // one level
  texs.push_back(random_texture(rng, tex::Format::RGB16, 16, 16, true));  // not packed
  int taken = 0, declined = 0;
  for (size_t k = 0; k < texs.size(); ++k)
    for (Filter minf : kFilters)
      for (Filter magf : {Filter::Nearest, Filter::Linear})
        for (Wrap ws : {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat})
          for (Wrap wt : {Wrap::Repeat, Wrap::ClampToEdge})
            for (Precision p : {Precision::Exact, Precision::Hardware})
              for (int batch = 0; batch < 10; ++batch) {
                tex::Sampler2D smp{.texture = &texs[k], .unit = kUnit};
                smp.state = {.min_filter = minf, .mag_filter = magf, .wrap_s = ws, .wrap_t = wt, .precision = p};
                smp.state.srgb = batch == 5 && k == 0;
                smp.state.lod_bias = batch == 4 ? 2.0f : 0.0f;  // magnified quads made minified
                // Magnified (batches 0, 1, 4, 5), rho exactly 1 (2: magnified too), minified (3).
                const float size = static_cast<float>(texs[k].width(0));
                const float step = batch == 2 ? 1.0f / size : batch == 3 ? 3.0f / size : 0.4f / size;
                alignas(64) float s[kW], t[kW];
                if (batch == 6) {
                  // Every quad its own level of detail: magnified, rho 1, between levels, beyond
                  // the last level (the lanes' choices differ within the batch).
                  const float pick[] = {0.4f, 1.0f, 1.5f, 3.0f, 5.0f, 11.0f, 600.0f, 1e9f};
                  float steps[4];
                  for (float& d : steps) d = pick[rng() % 8] / size;
                  quads(rng, steps, rng() % 2 == 0, s, t);
                } else if (batch == 7) {
                  // Magnified quads and quads between levels 0 and 1 (rho in (1, 2)), the first
                  // one always between: the normal map's batches at about one texel per pixel.
                  const float pick[] = {0.4f, 1.0f, 1.05f, 1.5f, 1.99f};
                  float steps[4];
                  for (float& d : steps) d = pick[rng() % 5] / size;
                  steps[0] = 1.3f / size;
                  quads(rng, steps, false, s, t);
                } else if (batch == 8) {
                  // Quads beyond the last level (level q alone, no second lookup) and magnified ones.
                  const float pick[] = {0.4f, 600.0f, 1e9f};
                  float steps[4];
                  for (float& d : steps) d = pick[rng() % 3] / size;
                  steps[0] = 600.0f / size;
                  quads(rng, steps, false, s, t);
                } else if (batch == 9) {
                  // Every quad between levels 1 and 2, or every one between 2 and 3: one first level
                  // for all lanes, not level 0.
                  const float pick[2][3] = {{2.5f, 3.0f, 3.9f}, {5.0f, 6.0f, 7.5f}};
                  const int row = static_cast<int>(rng() % 2);
                  float steps[4];
                  for (float& d : steps) d = pick[row][rng() % 3] / size;
                  quads(rng, steps, false, s, t);
                } else {
                  quads(rng, step, batch == 1, s, t);
                }
                const bool inline_ok = check_2d(smp, s, t);
                if (HasFailure()) return;
                check_2d_pixels(smp, s, t, inline_ok, rng);
                if (HasFailure()) return;
                (inline_ok ? taken : declined)++;
                // The cases it must decline: nothing but exact, packed, bilinear magnification.
                const bool packed = k != 4, wraps_ok = (ws == Wrap::Repeat && wt == Wrap::Repeat && k != 2) ||
                                                       (ws == Wrap::ClampToEdge && wt == Wrap::ClampToEdge);
                if (!packed || !wraps_ok || p != Precision::Exact || magf != Filter::Linear || smp.state.srgb) {
                  EXPECT_FALSE(inline_ok);
                }
                // ... and the Chapter 8 normal map's: magnified quads, mipmapped, repeat, exact.
                if (k == 0 && wraps_ok && p == Precision::Exact && magf == Filter::Linear && batch == 0) {
                  EXPECT_TRUE(inline_ok) << tex::to_string(minf) << " batch " << batch;
                }
                // Minified quads of a mipmapped texture need a level of detail: the call, except
                // for LINEAR_MIPMAP_LINEAR without a bias (sample2D_minified), at any levels.
                const bool trilinear_ok = wraps_ok && packed && p == Precision::Exact && magf == Filter::Linear &&
                                          !smp.state.srgb && minf == Filter::LinearMipmapLinear;
                if ((batch == 3 || batch == 6 || batch == 8 || batch == 9) && k != 3 && minf != Filter::Linear) {
                  EXPECT_EQ(inline_ok, trilinear_ok) << tex::to_string(minf) << " batch " << batch;
                }
                if (batch == 7 && (k == 0 || k == 1) && wraps_ok && p == Precision::Exact && magf == Filter::Linear &&
                    !smp.state.srgb) {
                  // (LINEAR for both filters needs no level of detail at all.)
                  EXPECT_EQ(inline_ok, minf == Filter::LinearMipmapLinear || minf == Filter::Linear)
                      << tex::to_string(minf);
                }
                if (HasFailure()) return;
              }
  EXPECT_GT(taken, 100);
  EXPECT_GT(declined, 1000);
}

TEST(SamplerInline, MatchesCubeCallWhereItApplies) {
  std::mt19937 rng(37);
  const tex::TextureCube normcube = tex::make_normalization_cube(32);  // the Toolkit's
  std::array<tex::Texture2D, 6> faces;
  for (auto& f : faces) f = random_texture(rng, tex::Format::RGBA8, 16, 16, true);
  const tex::TextureCube mipped(faces);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(), 1e7f, -3e-8f};
  int taken = 0;
  for (const tex::TextureCube* cube : {&normcube, &mipped})
    for (Filter minf : kFilters)
      for (Filter magf : {Filter::Nearest, Filter::Linear})
        for (Precision p : {Precision::Exact, Precision::Hardware})
          for (Wrap w : {Wrap::ClampToEdge, Wrap::Repeat})
            for (int variant = 0; variant < 3; ++variant)
              for (int batch = 0; batch < 4; ++batch) {
                tex::SamplerCube smp{.texture = cube, .unit = kUnit};
                smp.state.min_filter = minf;
                smp.state.mag_filter = magf;
                smp.state.precision = p;
                smp.state.wrap_s = smp.state.wrap_t = w;
                smp.state.seamless = variant == 1;
                smp.renormalize = variant == 2;
                alignas(64) float x[kW], y[kW], z[kW];
                for (int i = 0; i < kW; ++i) {
                  x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);
                  const int k = static_cast<int>(rng() % 8);
                  if (k == 0) x[i] = y[i];  // ties
                  if (k == 1) z[i] = std::fabs(x[i]) * (rng() % 2 ? 1.0f : -1.0f);
                  if (k == 2) x[i] = special[rng() % 9], y[i] = special[rng() % 9], z[i] = special[rng() % 9];
                  if (batch == 0) x[i] = 1.0f + 0.01f * static_cast<float>(i), y[i] *= 0.1f, z[i] *= 0.1f;  // one face
                }
                const bool inline_ok = check_cube(smp, x, y, z);
                if (HasFailure()) return;
                taken += inline_ok;
                const bool lod = cube == &mipped && minf != Filter::Nearest && minf != Filter::Linear;
                const bool applies = variant == 0 && p == Precision::Exact && w == Wrap::ClampToEdge &&
                                     magf == Filter::Linear && !lod && tex::fast::filter_is_linear(minf);
                EXPECT_EQ(inline_ok, applies) << tex::to_string(minf) << " / " << tex::to_string(magf) << " variant "
                                              << variant;
                if (HasFailure()) return;
              }
  EXPECT_GT(taken, 0);
}

// Batches whose 16 lanes lie within a texel or two of each other: the windows of rows, which for
// RGB8 read the decoded planes (Texture2D / TextureCube::unorm_planes()), near every edge of the
// level or face (rows outside it, columns moved inside it) and across them (the gathers).
TEST(SamplerInline, CoherentBatchesMatchCall) {
  std::mt19937 rng(43);
  for (const int size : {8, 16, 32, 128}) {
    const tex::Texture2D rgb = random_texture(rng, tex::Format::RGB8, size, size, true);
    const tex::Texture2D rgba = random_texture(rng, tex::Format::RGBA8, size, size, true);
    ASSERT_EQ(rgb.unorm_planes().size(), 3 * rgb.packed().size());
    EXPECT_TRUE(rgba.unorm_planes().empty());
    const float fs = static_cast<float>(size);
    const float edges[] = {0.0f, 1.0f, 0.5f / fs, 1.0f - 0.5f / fs, 1.5f / fs, 1.0f - 2.5f / fs, 7.5f / fs};
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (const tex::Texture2D* t2 : {&rgb, &rgba})
      for (Wrap w : {Wrap::Repeat, Wrap::ClampToEdge})
        for (int batch = 0; batch < 64; ++batch) {
          tex::Sampler2D smp{.texture = t2, .unit = kUnit};
          smp.state = {.min_filter = Filter::LinearMipmapLinear, .mag_filter = Filter::Linear, .wrap_s = w, .wrap_t = w};
          const float s0 = batch % 3 == 0 ? edges[rng() % 7] : u(rng), t0 = batch % 2 == 0 ? edges[rng() % 7] : u(rng);
          const float spread = (batch % 4 + 0.5f) * 0.5f / fs;
          std::uniform_real_distribution<float> j(-spread, spread);
          alignas(64) float s[kW], t[kW];
          for (int q = 0; q < kW; q += 4) {  // magnified quads (0.25 texel apart)
            const float sq = s0 + j(rng), tq = t0 + j(rng), d = 0.25f / fs;
            s[q] = sq, s[q + 1] = sq + d, s[q + 2] = sq, s[q + 3] = sq + d;
            t[q] = tq, t[q + 1] = tq, t[q + 2] = tq + d, t[q + 3] = tq + d;
          }
          EXPECT_TRUE(check_2d(smp, s, t)) << "size " << size;
          if (HasFailure()) return;
        }
    // Cube faces: directions a little apart around points of every face, its edges and corners.
    std::array<tex::Texture2D, 6> faces;
    for (auto& f : faces) f = random_texture(rng, tex::Format::RGB8, size, size, false);
    const tex::TextureCube cube(faces);
    ASSERT_EQ(cube.unorm_planes().size(), 3 * cube.packed().size());
    EXPECT_TRUE(cube.face(0).unorm_planes().empty());  // the cube's planes replace its faces'
    const float cedges[] = {-1.0f, 1.0f, -0.999f, 0.999f, 0.0f, 1.0f - 3.0f / fs};
    std::uniform_real_distribution<float> v(-1.0f, 1.0f);
    for (int batch = 0; batch < 96; ++batch) {
      tex::SamplerCube smp{.texture = &cube, .unit = kUnit};
      const int axis = batch % 6;
      alignas(64) float x[kW], y[kW], z[kW];
      float* sc = axis / 2 == 0 ? y : x;
      float* tc = axis / 2 == 2 ? y : z;
      float* ma = axis / 2 == 0 ? x : axis / 2 == 1 ? y : z;
      const float a0 = batch % 3 == 0 ? cedges[rng() % 6] : v(rng), b0 = batch % 2 == 0 ? cedges[rng() % 6] : v(rng);
      const float spread = (batch % 4 + 0.5f) / fs;  // up to 1.75 texels
      std::uniform_real_distribution<float> j(-spread, spread);
      for (int i = 0; i < kW; ++i) sc[i] = a0 + j(rng), tc[i] = b0 + j(rng), ma[i] = axis % 2 ? -1.0f : 1.0f;
      EXPECT_TRUE(check_cube(smp, x, y, z)) << "size " << size;
      if (HasFailure()) return;
    }
  }
}

TEST(SamplerInline, MathNormalizeMatchesCall) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  const float special[] = {0.0f, -0.0f, 1e-30f, 1e30f, std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(), 1e-20f, 3e19f};
  for (int math = 0; math <= static_cast<int>(tex::MathNormalize::None); ++math)
    for (int batch = 0; batch < 20; ++batch) {
      tex::SamplerCube smp{.method = tex::NormalizeMethod::Math, .math = static_cast<uint8_t>(math), .unit = kUnit};
      alignas(64) float x[kW], y[kW], z[kW];
      for (int i = 0; i < kW; ++i) {
        x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);
        if (rng() % 6 == 0) x[i] = special[rng() % 8], y[i] = special[rng() % 8], z[i] = special[rng() % 8];
        if (i == 3) x[i] = y[i] = z[i] = 0.0f;  // the zero vector stays zero
      }
      const bool inline_ok = check_cube(smp, x, y, z);
      if (HasFailure()) return;
      // Inline only for MathNormalize::Float (0), the scenes' --normalize math; the profiler's
      // other normalizations go through the call.
      EXPECT_EQ(inline_ok, math == 0) << "math " << math;
    }
  for (tex::NormalizeMethod m : {tex::NormalizeMethod::Reference, tex::NormalizeMethod::None}) {
    tex::SamplerCube smp{.method = m, .unit = kUnit};
    alignas(64) float x[kW] = {1.0f}, y[kW] = {}, z[kW] = {};
    EXPECT_FALSE(check_cube(smp, x, y, z)) << tex::to_string(m);
  }
  tex::SamplerCube unbound{.unit = kUnit};  // a cube map method with no texture: the call's (0, 0, 0, 1)
  alignas(64) float x[kW] = {1.0f}, y[kW] = {}, z[kW] = {};
  EXPECT_FALSE(check_cube(unbound, x, y, z));
}

}  // namespace
