// 2D sampling: texel centres and bilinear weights, wrap modes (borders, ±1e7, NaN), LOD and mip
// selection against analytic derivatives, Hardware vs Exact, batches, formats, validation, names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "pipeline/counters.h"
#include "textures/sampler.h"
#include "textures/sampler_reference.h"
#include "textures/texture.h"

namespace {

using tex::Filter;
using tex::Format;
using tex::Wrap;

std::array<float, 4> sample1(const tex::Sampler2D& s, float u, float v, float lod = 0.0f) {
  float out[4];
  tex::sample2D(s, &u, &v, 1, out, lod);
  return {out[0], out[1], out[2], out[3]};
}

/// Sample a whole quad whose lane 0 is at (s0, t0) and whose x / y neighbours are offset by
/// (dsdx, dtdx) and (dsdy, dtdy); returns lane 0.
std::array<float, 4> sample_quad(const tex::Sampler2D& s, float s0, float t0, float dsdx, float dtdx, float dsdy,
                                 float dtdy) {
  float ss[4] = {s0, s0 + dsdx, s0 + dsdy, s0 + dsdx + dsdy};
  float tt[4] = {t0, t0 + dtdx, t0 + dtdy, t0 + dtdx + dtdy};
  float out[16];
  tex::sample2D(s, ss, tt, 4, out);
  return {out[0], out[4], out[8], out[12]};
}

tex::Texture2D linear_r32f(int w, int h) {
  std::vector<float> v(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v[static_cast<size_t>(y) * w + x] = static_cast<float>(x + 10 * y);
  return tex::Texture2D::from_floats(Format::R32F, w, h, v);
}

/// 64x64 R32F whose level L holds the constant L (7 levels).
tex::Texture2D level_index_texture() {
  tex::Texture2D t = tex::Texture2D::from_floats(Format::R32F, 64, 64, std::vector<float>(64 * 64, 0.0f));
  std::vector<tex::Level> levels;
  for (int l = 0, size = 64; size >= 1; ++l, size /= 2) {
    auto lt = tex::Texture2D::from_floats(Format::R32F, size, size,
                                          std::vector<float>(static_cast<size_t>(size) * size, float(l)));
    levels.push_back(lt.level(0));
  }
  t.set_levels(std::move(levels));
  return t;
}

TEST(Sampler2D, BilinearExactAtTexelCentresAndMidpoints) {
  const auto t = linear_r32f(4, 4);
  tex::Sampler2D s{.texture = &t};
  s.state.min_filter = Filter::Linear;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      // Centre: weight exactly 1 on one texel.
      EXPECT_EQ(sample1(s, (x + 0.5f) / 4, (y + 0.5f) / 4)[0], float(x + 10 * y));
      // Between centres: weights exactly one half.
      if (x < 3 && y < 3) {
        EXPECT_EQ(sample1(s, (x + 1.0f) / 4, (y + 1.0f) / 4)[0], x + 0.5f + 10 * (y + 0.5f));
      }
    }
  // Bilinear reproduces a linear function anywhere between centres: u = 4 s − 0.5.
  const auto r = sample1(s, 0.3f, 0.6f);
  EXPECT_NEAR(r[0], (4 * 0.3f - 0.5f) + 10 * (4 * 0.6f - 0.5f), 1e-5);
  EXPECT_EQ(r[1], 0.0f);
  EXPECT_EQ(r[2], 0.0f);
  EXPECT_EQ(r[3], 1.0f);
  // NEAREST: texel floor(s * w).
  s.state.mag_filter = Filter::Nearest;
  EXPECT_EQ(sample1(s, 0.49f, 0.26f)[0], 1.0f + 10.0f);
  EXPECT_EQ(sample1(s, 0.5f, 0.25f)[0], 2.0f + 10.0f);
}

TEST(Sampler2D, UnormTexelsAtCentresDecodeByteOver255) {
  std::vector<uint8_t> d = {0, 10, 20, 30, 255, 128, 7, 9};
  const tex::Texture2D t(Format::RGBA8, 2, 1, d);
  tex::Sampler2D s{.texture = &t};
  const auto a = sample1(s, 0.25f, 0.5f), b = sample1(s, 0.75f, 0.5f);
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(a[c], d[c] / 255.0f);
    EXPECT_EQ(b[c], d[4 + c] / 255.0f);
  }
}

struct WrapCase {
  Wrap wrap;
  float s;
  float expected;
};

TEST(Sampler2D, WrapModesAtBorders) {
  // 4x1 texels 1, 2, 3, 4; LINEAR; u = 4 s − 0.5.
  const auto t = tex::Texture2D::from_floats(Format::R32F, 4, 1, {1, 2, 3, 4});
  const WrapCase cases[] = {
      {Wrap::Repeat, 0.0f, 2.5f},          {Wrap::ClampToEdge, 0.0f, 1.0f},   {Wrap::MirroredRepeat, 0.0f, 1.0f},
      {Wrap::Repeat, 1.0f, 2.5f},          {Wrap::ClampToEdge, 1.0f, 4.0f},   {Wrap::MirroredRepeat, 1.0f, 4.0f},
      {Wrap::Repeat, 1.125f, 1.0f},        {Wrap::ClampToEdge, 1.125f, 4.0f}, {Wrap::MirroredRepeat, 1.125f, 4.0f},
      {Wrap::Repeat, -0.125f, 4.0f},       {Wrap::ClampToEdge, -0.125f, 1.0f}, {Wrap::MirroredRepeat, -0.125f, 1.0f},
      {Wrap::Repeat, 1.375f, 2.0f},        {Wrap::MirroredRepeat, 1.375f, 3.0f},
      {Wrap::MirroredRepeat, -0.375f, 2.0f},  // i = −2 mirrors to texel 1
      {Wrap::Repeat, -2.875f, 1.0f},          // u = −12: texel −12 mod 4 = 0
  };
  for (const auto& c : cases) {
    tex::Sampler2D s{.texture = &t};
    s.state.wrap_s = c.wrap;
    s.state.wrap_t = c.wrap;
    EXPECT_EQ(sample1(s, c.s, 0.5f)[0], c.expected) << tex::to_string(c.wrap) << " s=" << c.s;
  }
}

TEST(Sampler2D, HugeAndNaNCoordinatesStayInRange) {
  const auto t4 = tex::Texture2D::from_floats(Format::R32F, 4, 1, {1, 2, 3, 4});
  const auto t3 = tex::Texture2D::from_floats(Format::R32F, 3, 1, {1, 2, 3});
  for (const auto* t : {&t4, &t3}) {
    for (Wrap w : {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat}) {
      tex::Sampler2D s{.texture = t};
      s.state.wrap_s = s.state.wrap_t = w;
      s.state.mag_filter = Filter::Nearest;
      const float last = float(t->width());
      // NEAREST at ±1e7: 1e7 * w is an exact even integer, so repeat and mirror give texel 0.
      const float at_pos = sample1(s, 1e7f, 0.5f)[0], at_neg = sample1(s, -1e7f, 0.5f)[0];
      if (w == Wrap::ClampToEdge) {
        EXPECT_EQ(at_pos, last);
        EXPECT_EQ(at_neg, 1.0f);
      } else {
        EXPECT_EQ(at_pos, 1.0f) << tex::to_string(w);
        EXPECT_EQ(at_neg, 1.0f) << tex::to_string(w);
      }
      // NaN coordinates sample as 0.
      EXPECT_EQ(sample1(s, NAN, 0.5f)[0], sample1(s, 0.0f, 0.5f)[0]);
      s.state.mag_filter = Filter::Linear;
      EXPECT_EQ(sample1(s, NAN, NAN)[0], sample1(s, 0.0f, 0.0f)[0]);
      for (float c : {1e7f, -1e7f, 1e7f + 1.0f, 3.3e9f, -7.7e19f, 1e38f, -INFINITY, INFINITY, 16777217.0f}) {
        const float v = sample1(s, c, c)[0];
        EXPECT_TRUE(v >= 1.0f && v <= last) << tex::to_string(w) << " " << c << " -> " << v;
      }
    }
  }
}

TEST(Sampler2D, LodFromAnalyticDerivatives) {
  const auto t = level_index_texture();
  tex::Sampler2D s{.texture = &t};
  s.state.min_filter = Filter::LinearMipmapLinear;
  const float d = 1.0f / 64.0f;  // one texel of level 0
  // rho = 4 texels -> lambda = 2.
  EXPECT_FLOAT_EQ(sample_quad(s, 0.3f, 0.4f, 4 * d, 0, 0, 1 * d)[0], 2.0f);
  // rho = max(|(3, 4)|, |(1, 0)|) = 5 -> lambda = log2 5.
  EXPECT_NEAR(sample_quad(s, 0.3f, 0.4f, 3 * d, 4 * d, d, 0)[0], std::log2(5.0), 1e-5);
  // y derivative dominating, sqrt(8) -> 1.5.
  EXPECT_NEAR(sample_quad(s, 0.3f, 0.4f, d, 0, 2 * d, 2 * d)[0], 1.5, 1e-5);
  // Magnification (lambda = −1): level 0.
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 0.5f * d, 0, 0, 0.5f * d)[0], 0.0f);
  // Beyond the last level: clamped to level 6.
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 1024 * d, 0, 0, 0)[0], 6.0f);
  // Bias.
  s.state.lod_bias = 1.0f;
  EXPECT_FLOAT_EQ(sample_quad(s, 0.3f, 0.4f, 4 * d, 0, 0, 0)[0], 3.0f);
  s.state.lod_bias = 0.0f;
  // NEAREST mip selection: level ceil(lambda + 0.5) − 1.
  s.state.min_filter = Filter::NearestMipmapNearest;
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 3 * d, 4 * d, 0, 0)[0], 2.0f);  // lambda 2.32
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, d, 0, 2 * d, 2 * d)[0], 1.0f);  // lambda 1.5 exactly -> 1
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 3.1f * d, 0, 0, 0)[0], 2.0f);   // lambda 1.63
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 1.3f * d, 0, 0, 0)[0], 0.0f);   // lambda 0.38 <= 0.5
  s.state.min_filter = Filter::LinearMipmapNearest;
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 3 * d, 4 * d, 0, 0)[0], 2.0f);
  // Non-mipmap min filter: always level 0.
  s.state.min_filter = Filter::Linear;
  EXPECT_EQ(sample_quad(s, 0.3f, 0.4f, 16 * d, 0, 0, 0)[0], 0.0f);
  // Explicit lod without quads (n = 1).
  s.state.min_filter = Filter::LinearMipmapLinear;
  EXPECT_FLOAT_EQ(sample1(s, 0.3f, 0.4f, 2.25f)[0], 2.25f);
  EXPECT_EQ(sample1(s, 0.3f, 0.4f, -3.0f)[0], 0.0f);
  // Hardware: the mip fraction quantised to 8 bits: log2 5 = 2.3219 -> 2 + 82/256.
  s.state.precision = tex::Precision::Hardware;
  EXPECT_FLOAT_EQ(sample_quad(s, 0.3f, 0.4f, 3 * d, 4 * d, 0, 0)[0], 2.0f + 82.0f / 256.0f);
}

// GL's c = 0 rule at its edge: rho <= 1 is magnification (the mag filter, level 0), rho just
// above 1 is minification (trilinear from level 0 towards level 1, by a fraction of about 1.7e-7);
// a LOD bias moves the edge. Both paths (RGBA8: the SIMD fast path; the scalar reference), one
// quad and a batch of four, where the quads' lambdas differ or agree.
TEST(Sampler2D, MagnificationEndsAtRhoOne) {
  // 64x64 RGBA8; level L is the constant 16 L / 255 in red.
  tex::Texture2D t(Format::RGBA8, 64, 64, std::vector<uint8_t>(64 * 64 * 4, 0));
  std::vector<tex::Level> levels;
  for (int l = 0, size = 64; size >= 1; ++l, size /= 2) {
    tex::Level lv{size, size, std::vector<uint8_t>(static_cast<size_t>(size) * size * 4, 0)};
    for (size_t i = 0; i < lv.data.size(); i += 4) lv.data[i] = static_cast<uint8_t>(16 * l);
    levels.push_back(std::move(lv));
  }
  t.set_levels(std::move(levels));
  tex::Sampler2D s{.texture = &t};
  s.state.min_filter = Filter::LinearMipmapLinear;
  s.state.mag_filter = Filter::Nearest;
  ASSERT_TRUE(tex::detail::fast_path_applies(s));
  const float one = 1.0f / 64.0f;  // s offset of one level-0 texel: rho = 1 exactly
  const float above = std::nextafter(1.0f, 2.0f) / 64.0f, below = std::nextafter(1.0f, 0.0f) / 64.0f;
  const float level1 = 16.0f / 255.0f;
  struct Case {
    float ds, bias;
    bool minified;
  };
  const Case cases[] = {{below, 0.0f, false}, {one, 0.0f, false}, {above, 0.0f, true},
                        {one, 0.5f, true},    {one, -0.5f, false}, {1.2f * one, -0.5f, false},
                        {2.0f * one, -0.5f, true}};
  for (const Case& c : cases) {
    s.state.lod_bias = c.bias;
    for (bool reference : {false, true}) {
      // Quad k of the batch: lane 0 at s = 0.25 k, its x neighbour c.ds further; quads 1 and 3 are
      // magnified by rho = 1/2 when `mixed`, else every quad is the case's.
      for (bool mixed : {false, true}) {
        float ss[16], tt[16], out[64];
        for (int q = 0; q < 4; ++q) {
          const float ds = mixed && (q & 1) ? 0.5f * one : c.ds;
          const float s0 = 0.0f;
          ss[4 * q] = s0, ss[4 * q + 1] = s0 + ds, ss[4 * q + 2] = s0, ss[4 * q + 3] = s0 + ds;
          for (int i = 0; i < 4; ++i) tt[4 * q + i] = 0.25f * static_cast<float>(q) + 0.1f;
        }
        if (reference) tex::detail::sample2D_reference(s, ss, tt, 16, out);
        else tex::sample2D(s, ss, tt, 16, out);
        for (int q = 0; q < 4; ++q) {
          const bool minified = c.minified && !(mixed && (q & 1));
          const float r = out[4 * q];  // red of lane 0 of quad q
          SCOPED_TRACE(::testing::Message() << "ds*64 " << c.ds * 64 << " bias " << c.bias << " quad " << q
                                            << (reference ? " reference" : " fast") << (mixed ? " mixed" : ""));
          if (!minified) {
            EXPECT_EQ(r, 0.0f);  // level 0 alone
          } else {
            EXPECT_GT(r, 0.0f);  // some of level 1
            EXPECT_LT(r, level1);
          }
        }
      }
    }
  }
}

TEST(Sampler2D, LodUsesTheQuadsLane0Differences) {
  // LOD is per quad and coarse: ddx = lane1 − lane0, ddy = lane2 − lane0; lane 3 is ignored.
  const auto t = level_index_texture();
  tex::Sampler2D s{.texture = &t};
  s.state.min_filter = Filter::LinearMipmapLinear;
  const float d = 1.0f / 64.0f;
  float ss[8] = {0.2f, 0.2f + 4 * d, 0.2f, 0.9f, 0.5f, 0.5f, 0.5f, 0.5f};
  float tt[8] = {0.2f, 0.2f, 0.2f, 0.1f, 0.5f, 0.5f, 0.5f + 8 * d, 0.5f};
  float out[32];
  tex::sample2D(s, ss, tt, 8, out);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(out[i], 2.0f);
  for (int i = 4; i < 8; ++i) EXPECT_FLOAT_EQ(out[i], 3.0f);
}

TEST(Sampler2D, HardwareBilinearWeightsAre8Bit) {
  // Two texels 0 and 255; s = 0.4 gives frac 0.3 -> weight round(76.8) = 77 of 256.
  const tex::Texture2D t(Format::R8, 2, 1, {0, 255});
  tex::Sampler2D s{.texture = &t};
  s.state.wrap_s = Wrap::ClampToEdge;
  s.state.precision = tex::Precision::Hardware;
  EXPECT_EQ(sample1(s, 0.4f, 0.5f)[0], 77.0f / 256.0f);
  s.state.precision = tex::Precision::Exact;
  EXPECT_NEAR(sample1(s, 0.4f, 0.5f)[0], 0.3f, 1e-6);
}

TEST(Sampler2D, HardwareWithinDocumentedBoundOfExact) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<uint8_t> d(32 * 16 * 4);
  for (auto& b : d) b = static_cast<uint8_t>(byte(rng));
  for (Format f : {Format::RGBA8, Format::RGBA16, Format::RGBA32F}) {
    tex::Texture2D t;
    if (f == Format::RGBA8) {
      t = tex::Texture2D(f, 32, 16, d);
    } else {
      std::vector<float> v(d.size());
      for (size_t i = 0; i < d.size(); ++i) v[i] = d[i] / 255.0f;
      t = tex::Texture2D::from_floats(f, 32, 16, v);
    }
    t.generate_mipmaps();
    std::uniform_real_distribution<float> u(-2.0f, 3.0f), du(0.0f, 0.2f);
    for (Filter min : {Filter::Linear, Filter::LinearMipmapLinear}) {
      tex::Sampler2D ex{.texture = &t}, hw{.texture = &t};
      ex.state.min_filter = hw.state.min_filter = min;
      hw.state.precision = tex::Precision::Hardware;
      const float bound = tex::kHardwareBilinearBound +
                          (min == Filter::LinearMipmapLinear ? tex::kHardwareMipFractionBound : 0.0f) + 1e-6f;
      for (int k = 0; k < 200; ++k) {
        float ss[4], tt[4], a[16], b[16];
        const float s0 = u(rng), t0 = u(rng), dx = du(rng), dy = du(rng);
        ss[0] = s0, ss[1] = s0 + dx, ss[2] = s0, ss[3] = s0 + dx;
        tt[0] = t0, tt[1] = t0, tt[2] = t0 + dy, tt[3] = t0 + dy;
        tex::sample2D(ex, ss, tt, 4, a);
        tex::sample2D(hw, ss, tt, 4, b);
        for (int i = 0; i < 16; ++i) ASSERT_NEAR(a[i], b[i], bound) << tex::to_string(f) << " " << i;
      }
    }
  }
}

TEST(Sampler2D, SameResultsForAnyBatching) {
  std::mt19937 rng(7);
  std::vector<uint8_t> d(64 * 64 * 3);
  for (auto& b : d) b = static_cast<uint8_t>(rng() & 255);
  tex::Texture2D t(Format::RGB8, 64, 64, d);
  t.generate_mipmaps();
  std::uniform_real_distribution<float> u(-1.0f, 2.0f), du(-0.05f, 0.05f);
  constexpr int N = 64;
  float ss[N], tt[N];
  for (int q = 0; q < N; q += 4) {
    const float s0 = u(rng), t0 = u(rng), ax = du(rng), ay = du(rng), bx = du(rng), by = du(rng);
    for (int i = 0; i < 4; ++i) {
      ss[q + i] = s0 + (i & 1) * ax + ((i >> 1) & 1) * bx;
      tt[q + i] = t0 + (i & 1) * ay + ((i >> 1) & 1) * by;
    }
  }
  for (auto prec : {tex::Precision::Exact, tex::Precision::Hardware}) {
    tex::Sampler2D s{.texture = &t};
    s.state.min_filter = Filter::LinearMipmapLinear;
    s.state.precision = prec;
    float all[4 * N];
    tex::sample2D(s, ss, tt, N, all);
    for (int batch : {4, 8, 16}) {
      for (int b0 = 0; b0 < N; b0 += batch) {
        float part[4 * 16];
        tex::sample2D(s, ss + b0, tt + b0, batch, part);
        for (int i = 0; i < batch; ++i)
          for (int c = 0; c < 4; ++c) ASSERT_EQ(part[c * batch + i], all[c * N + b0 + i]);
      }
    }
    float other[4 * N];
    std::thread th([&] { tex::sample2D(s, ss, tt, N, other); });
    th.join();
    for (int i = 0; i < 4 * N; ++i) ASSERT_EQ(other[i], all[i]);
    // A quad with zero derivatives (lambda = −inf, magnified) equals n = 1 with explicit lod 0.
    for (int i = 0; i < N; ++i) {
      float qs[4] = {ss[i], ss[i], ss[i], ss[i]}, qt[4] = {tt[i], tt[i], tt[i], tt[i]}, qo[16];
      tex::sample2D(s, qs, qt, 4, qo);
      const auto one = sample1(s, ss[i], tt[i], 0.0f);
      for (int c = 0; c < 4; ++c) ASSERT_EQ(qo[c * 4], one[c]);
    }
    // n not a multiple of 4: every lane uses the explicit lod, as n = 1 does.
    float odd[4 * 17];
    tex::sample2D(s, ss, tt, 17, odd, 1.7f);
    for (int i = 0; i < 17; ++i) {
      const auto one = sample1(s, ss[i], tt[i], 1.7f);
      for (int c = 0; c < 4; ++c) ASSERT_EQ(odd[c * 17 + i], one[c]);
    }
  }
}

TEST(Sampler2D, CountersPerUnit) {
  const auto t = level_index_texture();
  tex::Sampler2D s{.texture = &t, .unit = 5};
  s.state.min_filter = Filter::LinearMipmapLinear;
  auto& ctr = cgp::thread_texture_counters();
  const uint64_t c0 = ctr.calls[5], t0 = ctr.texels[5];
  const float d = 1.0f / 64.0f;
  sample_quad(s, 0.3f, 0.4f, 3 * d, 0, 0, 0);  // trilinear: 8 texels a lane
  EXPECT_EQ(ctr.calls[5] - c0, 4u);
  EXPECT_EQ(ctr.texels[5] - t0, 32u);
  tex::Sampler2D off{.texture = &t, .unit = 99};  // outside the counted units: not counted, no crash
  sample1(off, 0.5f, 0.5f);
}

TEST(Sampler2D, UnboundSamplerGivesOpaqueBlack) {
  tex::Sampler2D s;
  const auto r = sample1(s, 0.5f, 0.5f);
  EXPECT_EQ(r, (std::array<float, 4>{0, 0, 0, 1}));
}

TEST(Sampler2D, SrgbDecodesColourNotAlpha) {
  const tex::Texture2D t(Format::RGBA8, 1, 1, {128, 0, 255, 128});
  tex::Sampler2D s{.texture = &t};
  s.state.srgb = true;
  const auto r = sample1(s, 0.5f, 0.5f);
  EXPECT_NEAR(r[0], std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
  EXPECT_EQ(r[1], 0.0f);
  EXPECT_EQ(r[2], 1.0f);
  EXPECT_EQ(r[3], 128 / 255.0f);
}

TEST(Texture, FormatsDecodeWithGLDefaults) {
  EXPECT_EQ(tex::Texture2D(Format::R8, 1, 1, {51}).texel(0, 0, 0), (std::array<float, 4>{0.2f, 0, 0, 1}));
  EXPECT_EQ(tex::Texture2D(Format::RG8, 1, 1, {51, 255}).texel(0, 0, 0), (std::array<float, 4>{0.2f, 1, 0, 1}));
  const auto t16 = tex::Texture2D::from_floats(Format::RGBA16, 1, 1, {0.0f, 1.0f, 0.5f, 0.25f});
  const auto& l = t16.level(0);
  uint16_t u[4];
  std::memcpy(u, l.data.data(), 8);
  EXPECT_EQ(u[2], 32768);  // round(0.5 * 65535) = 32767.5 -> 32768
  EXPECT_EQ(u[3], 16384);  // round(16383.75)
  EXPECT_EQ(t16.texel(0, 0, 0)[2], 32768.0f / 65535.0f);
  const auto tf = tex::Texture2D::from_floats(Format::RGB32F, 1, 1, {-2.0f, 0.5f, 7.0f});
  EXPECT_EQ(tf.texel(0, 0, 0), (std::array<float, 4>{-2.0f, 0.5f, 7.0f, 1.0f}));
  EXPECT_EQ(tex::bytes_per_texel(Format::RGB16), 6);
  EXPECT_EQ(tex::channels(Format::RG8), 2);
}

TEST(Texture, ValidationThrowsOneLineErrors) {
  EXPECT_THROW(tex::Texture2D(Format::RGB8, 0, 4, {}), tex::Error);
  EXPECT_THROW(tex::Texture2D(Format::R8, 16385, 1, std::vector<uint8_t>(16385)), tex::Error);
  EXPECT_THROW(tex::Texture2D(Format::RGB8, 2, 2, std::vector<uint8_t>(11)), tex::Error);
  EXPECT_THROW(tex::Texture2D::from_floats(Format::RG8, 2, 2, std::vector<float>(7)), tex::Error);
  try {
    tex::Texture2D(Format::RGB8, 2, 2, std::vector<uint8_t>(11));
    FAIL();
  } catch (const tex::Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("12"), std::string::npos);
  }
  tex::Texture2D t(Format::R8, 4, 4, std::vector<uint8_t>(16));
  EXPECT_THROW((void)t.texel(1, 0, 0), tex::Error);
  EXPECT_THROW((void)t.texel(0, 4, 0), tex::Error);
  EXPECT_THROW((void)t.texel(0, 0, -1), tex::Error);
  std::vector<tex::Level> bad{t.level(0), tex::Level{3, 2, std::vector<uint8_t>(6)}};
  EXPECT_THROW(t.set_levels(bad), tex::Error);
  std::array<tex::Texture2D, 6> faces;
  for (auto& f : faces) f = tex::Texture2D(Format::R8, 2, 2, std::vector<uint8_t>(4));
  faces[3] = tex::Texture2D(Format::R8, 2, 1, std::vector<uint8_t>(2));
  EXPECT_THROW(tex::TextureCube{faces}, tex::Error);
}

TEST(Texture, BoxMipChainsIncludingNPOT) {
  tex::Texture2D t(Format::RGB8, 2, 2, {0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255});
  t.generate_mipmaps();
  ASSERT_EQ(t.levels(), 2);
  EXPECT_EQ(t.level(1).data, (std::vector<uint8_t>{191, 191, 191}));  // 765 / 4 = 191.25
  tex::Texture2D n(Format::R8, 5, 3, std::vector<uint8_t>(15, 100));
  n.generate_mipmaps();
  ASSERT_EQ(n.levels(), 3);  // 5x3, 2x1, 1x1
  EXPECT_EQ(n.width(1), 2);
  EXPECT_EQ(n.height(1), 1);
  EXPECT_EQ(n.level(2).data, (std::vector<uint8_t>{100}));
  tex::Texture2D w(Format::R8, 8, 1, {0, 8, 16, 24, 32, 40, 48, 56});
  w.generate_mipmaps();
  ASSERT_EQ(w.levels(), 4);
  EXPECT_EQ(w.level(1).data, (std::vector<uint8_t>{4, 20, 36, 52}));
}

TEST(Texture, NormalAverageMips) {
  // (1, 0, 0) and (0, 0, 1), range-compressed: average renormalised to (0.7071, 0, 0.7071).
  auto t = tex::Texture2D::from_floats(Format::RGB32F, 2, 1, {1.0f, 0.5f, 0.5f, 0.5f, 0.5f, 1.0f});
  t.generate_mipmaps(tex::MipFilter::NormalAverage);
  ASSERT_EQ(t.levels(), 2);
  const auto v = t.texel(1, 0, 0);
  EXPECT_NEAR(v[0], 0.5 * std::sqrt(0.5) + 0.5, 1e-6);
  EXPECT_NEAR(v[1], 0.5, 1e-6);
  EXPECT_NEAR(v[2], 0.5 * std::sqrt(0.5) + 0.5, 1e-6);
}

TEST(Names, EveryEnumRoundTrips) {
  auto check = [](auto values, std::initializer_list<std::string_view> names) {
    size_t i = 0;
    for (auto name : names) {
      std::remove_cvref_t<decltype(values[0])> e{};
      ASSERT_TRUE(tex::parse(name, e)) << name;
      EXPECT_EQ(e, values[i]);
      EXPECT_EQ(tex::to_string(e), name);
      ++i;
    }
    std::remove_cvref_t<decltype(values[0])> e{};
    EXPECT_FALSE(tex::parse("LINEAR", e));
    EXPECT_FALSE(tex::parse("", e));
  };
  check(std::array{Filter::Nearest, Filter::Linear, Filter::NearestMipmapNearest, Filter::LinearMipmapNearest,
                   Filter::NearestMipmapLinear, Filter::LinearMipmapLinear},
        {"nearest", "linear", "nearest_mipmap_nearest", "linear_mipmap_nearest", "nearest_mipmap_linear",
         "linear_mipmap_linear"});
  check(std::array{Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat},
        {"repeat", "clamp_to_edge", "mirrored_repeat"});
  check(std::array{tex::Precision::Exact, tex::Precision::Hardware}, {"exact", "hardware"});
  check(std::array{Format::RGB8, Format::RGBA8, Format::R8, Format::RG8, Format::RGB16, Format::RGBA16, Format::R32F,
                   Format::RGB32F, Format::RGBA32F},
        {"rgb8", "rgba8", "r8", "rg8", "rgb16", "rgba16", "r32f", "rgb32f", "rgba32f"});
}

}  // namespace
