// The samplers' fast path against the reference scalar path: bit equality on random and edge
// coordinates for every format, filter, wrap and precision the fast path covers.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "pipeline/counters.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler_reference.h"
#include "textures/texture.h"

namespace {

using tex::Filter;
using tex::Precision;
using tex::Wrap;

std::vector<float> coords(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  const float special[] = {0.0f, -0.0f, 1.0f, 0.5f, 1e7f, -1e7f, std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::infinity(), -1e30f, 4e18f, 0.5f / 64, 1.0f / 128,
                           63.5f / 64, -1.0f / 64, 3e9f};
  std::vector<float> v(static_cast<size_t>(n));
  for (auto& x : v) {
    const int k = pick(rng);
    if (k == 0) x = special[rng() % (sizeof(special) / sizeof(float))];
    else if (k == 1) x = static_cast<float>(static_cast<int>(rng() % 512) - 256) / 128.0f;  // texel edges
    else if (k == 2) x = (static_cast<float>(static_cast<int>(rng() % 256)) + 0.5f) / 64.0f;  // centres
    else x = u(rng);
  }
  return v;
}

/// Quads with a random footprint per quad (mixed LODs within a batch).
void quad_coords(std::mt19937& rng, int n, std::vector<float>& s, std::vector<float>& t) {
  s = coords(rng, n);
  t = coords(rng, n);
  std::uniform_real_distribution<float> d(-6.0f, 1.0f);
  for (int q = 0; q + 3 < n; q += 4) {
    if (rng() % 4 == 0) continue;  // keep some wild quads
    const float step = std::exp2(d(rng)) / 64.0f;
    s[q + 1] = s[q] + step, t[q + 1] = t[q];
    s[q + 2] = s[q], t[q + 2] = t[q] + step * (rng() % 2 ? 1.0f : 0.3f);
    s[q + 3] = s[q] + step, t[q + 3] = t[q + 2];
  }
}

void expect_same(const std::vector<float>& a, const std::vector<float>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], 4) != 0) {
      ADD_FAILURE() << what << ": element " << i << " fast " << a[i] << " reference " << b[i];
      return;
    }
}

const Filter kFilters[] = {Filter::Nearest, Filter::Linear, Filter::NearestMipmapNearest, Filter::LinearMipmapNearest,
                           Filter::NearestMipmapLinear, Filter::LinearMipmapLinear};

TEST(SamplerFast, Matches2DReferenceBitForBit) {
  std::mt19937 rng(11);
  // RGB8 brick map (mipmapped, 64x64), RGBA8 random 32x16 (mipmapped, non-square), RGB8 24x12
  // (non-power-of-two: CLAMP_TO_EDGE only on the fast path).
  std::vector<tex::Texture2D> texs;
  texs.push_back(tex::make_normal_map(tex::brick_height_field(64), {}, tex::Format::RGB8));
  {
    std::vector<uint8_t> d(32 * 16 * 4);
    for (auto& b : d) b = static_cast<uint8_t>(rng());
    tex::Texture2D t(tex::Format::RGBA8, 32, 16, d);
    t.generate_mipmaps();
    texs.push_back(t);
  }
  {
    std::vector<uint8_t> d(24 * 12 * 3);
    for (auto& b : d) b = static_cast<uint8_t>(rng());
    tex::Texture2D t(tex::Format::RGB8, 24, 12, d);
    t.generate_mipmaps();
    texs.push_back(t);
  }
  int fast_runs = 0;
  for (const auto& texture : texs)
    for (Filter minf : kFilters)
      for (Filter magf : {Filter::Nearest, Filter::Linear})
        for (Wrap ws : {Wrap::Repeat, Wrap::ClampToEdge})
          for (Wrap wt : {Wrap::Repeat, Wrap::ClampToEdge})
            for (Precision p : {Precision::Exact, Precision::Hardware})
              for (int n : {16, 64, 13, 4, 7}) {
                tex::Sampler2D smp{.texture = &texture};
                smp.state = {.min_filter = minf, .mag_filter = magf, .wrap_s = ws, .wrap_t = wt, .precision = p};
                smp.state.lod_bias = (rng() % 3 == 0) ? 0.75f : 0.0f;
                fast_runs += tex::detail::fast_path_applies(smp);
                std::vector<float> s, t;
                quad_coords(rng, n, s, t);
                const float lod = static_cast<float>(rng() % 9) * 0.5f - 1.0f;
                std::vector<float> a(4 * static_cast<size_t>(n)), b(a.size());
                tex::sample2D(smp, s.data(), t.data(), n, a.data(), lod);
                tex::detail::sample2D_reference(smp, s.data(), t.data(), n, b.data(), lod);
                expect_same(a, b, "sample2D");
                if (HasFailure()) return;
              }
  EXPECT_GT(fast_runs, 600);  // the fast path was taken (3 textures x 6 x 2 x 4 x 2 x 5, less NPOT repeat)
}

TEST(SamplerFast, MagnifiedBatchesMatchReference) {
  // Batches whose four quads are all magnified (rho <= 1, rho exactly 1, NaN differences) take the
  // fast path's level-0 shortcut; batches with one quad just above rho = 1 do not. Both must give
  // the reference's bits and its texel counts, for every filter pair, wrap and precision.
  std::mt19937 rng(23);
  tex::Texture2D texture = tex::make_normal_map(tex::brick_height_field(64), {}, tex::Format::RGB8);
  std::uniform_real_distribution<float> u(-2.0f, 3.0f), r(0.0f, 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto& ctr = cgp::thread_texture_counters();
  int batches = 0;
  for (Filter minf : kFilters)
    for (Filter magf : {Filter::Nearest, Filter::Linear})
      for (Wrap w : {Wrap::Repeat, Wrap::ClampToEdge})
        for (Precision p : {Precision::Exact, Precision::Hardware})
          for (int variant = 0; variant < 4; ++variant) {
            const int n = 64;
            std::vector<float> s(n), t(n);
            for (int q = 0; q < n; q += 4) {
              // rho (in level-0 texels) in [0, 1], exactly 1, or just above it (variant 3, one quad).
              float step = r(rng) / 64.0f;
              if (q % 16 == 4) step = 1.0f / 64.0f;
              if (variant == 3 && q == 8) step = std::nextafter(1.0f, 2.0f) / 64.0f;
              const float s0 = u(rng), t0 = u(rng);
              const bool diag = rng() % 2;
              s[q] = s0, t[q] = t0;
              s[q + 1] = s0 + (diag ? 0.6f : 1.0f) * step, t[q + 1] = t0 + (diag ? 0.8f * step : 0.0f);
              s[q + 2] = s0, t[q + 2] = t0 + step;
              s[q + 3] = s[q + 1], t[q + 3] = t[q + 2];
              if (variant == 2 && q % 16 == 12) s[q + 1] = nan;  // NaN rho: magnified
              if (variant == 1 && q % 16 == 0) t[q + 2] = nan;
            }
            tex::Sampler2D smp{.texture = &texture, .unit = 6};
            smp.state = {.min_filter = minf, .mag_filter = magf, .wrap_s = w, .wrap_t = w, .precision = p};
            ASSERT_TRUE(tex::detail::fast_path_applies(smp));
            std::vector<float> a(4 * static_cast<size_t>(n)), b(a.size());
            const uint64_t t0 = ctr.texels[6];
            tex::sample2D(smp, s.data(), t.data(), n, a.data());
            const uint64_t fast_texels = ctr.texels[6] - t0;
            tex::detail::sample2D_reference(smp, s.data(), t.data(), n, b.data());
            const uint64_t ref_texels = ctr.texels[6] - t0 - fast_texels;
            SCOPED_TRACE(::testing::Message() << "min " << tex::to_string(minf) << " mag " << tex::to_string(magf)
                                              << " variant " << variant);
            expect_same(a, b, "sample2D");
            EXPECT_EQ(fast_texels, ref_texels);
            if (HasFailure()) return;
            batches += n / 16;
          }
  EXPECT_EQ(batches, 6 * 2 * 2 * 2 * 4 * 4);
}

TEST(SamplerFast, EveryByteDecodesAsItsDivisionBy255) {
  // A 256x1 RGBA8 texture whose texel i holds (i, 255 - i, i * 7 mod 256, 128 + i / 2): NEAREST and
  // LINEAR lookups at the texel centres return the byte / 255.0f exactly on the fast path (16
  // lanes), as the reference path's kUnorm8 table does (GL: unorm c / (2^8 - 1)).
  std::vector<uint8_t> d(256 * 4);
  for (int i = 0; i < 256; ++i) {
    d[4 * i + 0] = static_cast<uint8_t>(i);
    d[4 * i + 1] = static_cast<uint8_t>(255 - i);
    d[4 * i + 2] = static_cast<uint8_t>((i * 7) & 255);
    d[4 * i + 3] = static_cast<uint8_t>(128 + i / 2);
  }
  const tex::Texture2D texture(tex::Format::RGBA8, 256, 1, d);
  std::vector<float> s(256), t(256, 0.5f);
  for (int i = 0; i < 256; ++i) s[static_cast<size_t>(i)] = (static_cast<float>(i) + 0.5f) / 256.0f;
  for (Filter f : {Filter::Nearest, Filter::Linear}) {
    tex::Sampler2D smp{.texture = &texture};
    smp.state = {.min_filter = f, .mag_filter = f, .wrap_s = Wrap::ClampToEdge, .wrap_t = Wrap::ClampToEdge};
    ASSERT_TRUE(tex::detail::fast_path_applies(smp));
    std::vector<float> out(4 * 256);
    tex::sample2D(smp, s.data(), t.data(), 256, out.data(), 0.0f);
    for (int c = 0; c < 4; ++c)  // out is SoA: channel c of lane i at out[c * n + i]
      for (int i = 0; i < 256; ++i) {
        const uint8_t byte = d[static_cast<size_t>(4 * i + c)];
        const float want = static_cast<float>(byte) / 255.0f, got = out[static_cast<size_t>(c * 256 + i)];
        ASSERT_EQ(std::memcmp(&got, &want, 4), 0) << "byte " << int(byte) << " gave " << got;
      }
  }
}

TEST(SamplerFast, MatchesCubeReferenceBitForBit) {
  std::mt19937 rng(5);
  const tex::TextureCube plain = tex::make_normalization_cube(16);
  std::array<tex::Texture2D, 6> faces;
  for (int f = 0; f < 6; ++f) {
    std::vector<uint8_t> d(8 * 8 * 4);
    for (auto& b : d) b = static_cast<uint8_t>(rng());
    faces[f] = tex::Texture2D(tex::Format::RGBA8, 8, 8, d);
    faces[f].generate_mipmaps();
  }
  const tex::TextureCube mipped(faces);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, std::numeric_limits<float>::quiet_NaN(), 1e7f, -3e-8f};
  for (const tex::TextureCube* cube : {&plain, &mipped})
    for (Filter minf : kFilters)
      for (Precision p : {Precision::Exact, Precision::Hardware})
        for (Wrap w : {Wrap::ClampToEdge, Wrap::Repeat})
          for (int n : {16, 32, 5}) {
            tex::SamplerCube smp{.texture = cube};
            smp.state.min_filter = minf;
            smp.state.precision = p;
            smp.state.wrap_s = smp.state.wrap_t = w;
            ASSERT_TRUE(tex::detail::fast_path_applies(smp));
            std::vector<float> x(static_cast<size_t>(n)), y(x.size()), z(x.size());
            for (int i = 0; i < n; ++i) {
              x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);
              const int k = static_cast<int>(rng() % 8);
              if (k == 0) x[i] = y[i];                              // ties
              if (k == 1) z[i] = std::fabs(x[i]) * (rng() % 2 ? 1.0f : -1.0f);
              if (k == 2) x[i] = special[rng() % 8], y[i] = special[rng() % 8], z[i] = special[rng() % 8];
              if (k == 3) x[i] *= 1e-6f, y[i] *= 1e-6f, z[i] *= 1e-6f;  // near zero
            }
            for (int q = 0; q + 3 < n; q += 4)  // close directions in most quads: real LODs
              if (rng() % 3)
                for (int j = 1; j < 4; ++j)
                  x[q + j] = x[q] + 0.01f * static_cast<float>(j), y[q + j] = y[q], z[q + j] = z[q];
            std::vector<float> a(4 * static_cast<size_t>(n)), b(a.size());
            tex::sampleCube(smp, x.data(), y.data(), z.data(), n, a.data(), 0.5f);
            tex::detail::sampleCube_reference(smp, x.data(), y.data(), z.data(), n, b.data(), 0.5f);
            expect_same(a, b, "sampleCube");
            if (HasFailure()) return;
          }
}

TEST(SamplerFast, CubeAxesOneAtATimeMatchReference) {
  // fuzz_sample_csv's corpus/sample_csv/cube_repeat_axes.csv: one lookup per call (15 padding
  // lanes) along each axis of the 4² Toolkit cube map, the way `cgpipe sample` calls it. Under
  // clang with AVX-512 the fast path returned wrong texels here (CMakeLists.txt, pipeline/lanes.h).
  const tex::TextureCube cube = tex::make_normalization_cube(4, tex::Format::RGB8, tex::CubeEncoding::Toolkit);
  const std::array<std::array<float, 3>, 7> dirs = {
      {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, 0, 0}}};
  int lookups = 0;
  for (Filter minf : kFilters)
    for (Filter magf : {Filter::Nearest, Filter::Linear})
      for (Wrap w : {Wrap::Repeat, Wrap::ClampToEdge})
        for (Precision p : {Precision::Exact, Precision::Hardware}) {
          tex::SamplerCube smp{.texture = &cube, .method = tex::NormalizeMethod::CubeMap};
          smp.state = {.min_filter = minf, .mag_filter = magf, .wrap_s = w, .wrap_t = w, .precision = p};
          ASSERT_TRUE(tex::detail::fast_path_applies(smp));
          for (const auto& d : dirs) {
            std::vector<float> a(4), b(4);
            tex::sampleCube(smp, &d[0], &d[1], &d[2], 1, a.data(), 0.0f);
            tex::detail::sampleCube_reference(smp, &d[0], &d[1], &d[2], 1, b.data(), 0.0f);
            SCOPED_TRACE(::testing::Message() << "min " << tex::to_string(minf) << " mag " << tex::to_string(magf)
                                              << " direction " << d[0] << "," << d[1] << "," << d[2]);
            expect_same(a, b, "sampleCube");
            if (HasFailure()) return;
            ++lookups;
          }
        }
  EXPECT_EQ(lookups, 6 * 2 * 2 * 2 * 7);
}

/// Coordinates on and around both edges of a size-texel axis (and beyond them): texel edges,
/// centres and points just inside / outside each, from −1.5 to +2.5 texture widths.
std::vector<float> edge_coords(int size) {
  std::vector<float> v;
  const float fs = static_cast<float>(size);
  for (int k = -3 * size; k <= 5 * size; ++k) {
    const float e = static_cast<float>(k) / (2.0f * fs);  // texel edges and centres
    v.push_back(e);
    v.push_back(std::nextafter(e, -10.0f));
    v.push_back(std::nextafter(e, 10.0f));
    v.push_back(e + 0.3f / fs);
  }
  for (float c : {0.0f, -0.0f, 1.0f, 0.25f / fs, 1.0f - 0.25f / fs, -0.25f / fs, 1.0f + 0.25f / fs})
    v.push_back(c);
  return v;
}

TEST(SamplerFast, RepeatWrapsNearTwoToThe31MatchReference) {
  // With AVX-512 the fast path floors u = s * w - 0.5 straight to an int32 and wraps it as
  // floor(u) & (w - 1) where every lane's |floor(u)| < 2^31, and in float otherwise. Above 2^31 a
  // float is a multiple of 256, so mod 1024 it can be 256, 512 or 768, where the int32 conversion's
  // INT_MIN would give 0: batches with every lane just below the bound, every lane above it, and
  // one lane above it among in-range lanes, both signs, against the reference. Heights 8 and 2:
  // the window of 4 rows moved inside the level, and no window (fewer than 4 rows).
  std::mt19937 rng(31);
  const int w = 1024;
  const float bound = 0x1p31f / w;  // s where u reaches 2^31
  std::vector<float> s, t;
  for (float sign : {1.0f, -1.0f})
    for (int variant = 0; variant < 3; ++variant)
      for (int lane = 0; lane < 16; ++lane) {
        const float k = static_cast<float>(lane);
        float x = std::nextafter(bound, 0.0f) - k * 0x1p-2f;  // below
        if (variant == 1) x = bound + k * 0x1p-2f;            // above
        if (variant == 2) x = lane == 7 ? bound + 3.0f * 0x1p-2f : k / 17.0f;
        s.push_back(sign * x);
        t.push_back(k / 13.0f);
      }
  const int n = static_cast<int>(s.size());
  int runs = 0;
  for (const int h : {8, 2}) {
    std::vector<uint8_t> d(static_cast<size_t>(w * h * 3));
    for (auto& b : d) b = static_cast<uint8_t>(rng());
    const tex::Texture2D texture(tex::Format::RGB8, w, h, d);
    ASSERT_FALSE(texture.unorm_planes().empty());
    for (Precision p : {Precision::Exact, Precision::Hardware})
      for (Filter f : {Filter::Linear, Filter::Nearest}) {
        tex::Sampler2D smp{.texture = &texture};
        smp.state = {.min_filter = f, .mag_filter = f, .wrap_s = Wrap::Repeat, .wrap_t = Wrap::Repeat, .precision = p};
        ASSERT_TRUE(tex::detail::fast_path_applies(smp));
        std::vector<float> a(4 * static_cast<size_t>(n)), b(a.size());
        tex::sample2D(smp, s.data(), t.data(), n, a.data());
        tex::detail::sample2D_reference(smp, s.data(), t.data(), n, b.data());
        SCOPED_TRACE(::testing::Message() << "height " << h << " filter " << tex::to_string(f));
        expect_same(a, b, "sample2D near 2^31 texels");
        if (HasFailure()) return;
        ++runs;
      }
  }
  EXPECT_EQ(runs, 8);
}

TEST(SamplerFast, BilinearPairsAtTheEdgesMatchReference) {
  // The fast path fetches the bilinear pair (x0, x0 + 1) of a row as one 64-bit element and
  // refetches lanes where x1 != x0 + 1 (REPEAT wrap at x0 = w − 1, CLAMP_TO_EDGE at either edge,
  // w = 1): small textures, every level, straddling both edges, against the reference.
  std::mt19937 rng(23);
  struct Case {
    int w, h;
    tex::Format f;
  };
  const Case cases[] = {{1, 7, tex::Format::RGBA8}, {7, 1, tex::Format::RGB8}, {1, 1, tex::Format::RGBA8},
                        {2, 2, tex::Format::RGBA8}, {3, 5, tex::Format::RGBA8}, {5, 3, tex::Format::RGB8},
                        {1, 8, tex::Format::RGBA8}, {4, 2, tex::Format::RGB8},  {8, 8, tex::Format::RGBA8}};
  int fast_runs = 0;
  for (const Case& c : cases)
    for (bool mip : {false, true}) {
      std::vector<uint8_t> d(static_cast<size_t>(c.w * c.h * (c.f == tex::Format::RGBA8 ? 4 : 3)));
      for (auto& b : d) b = static_cast<uint8_t>(rng());
      tex::Texture2D texture(c.f, c.w, c.h, d);
      if (mip) texture.generate_mipmaps();
      ASSERT_EQ(texture.packed().back(), 0u);  // the pad after the last texel
      const std::vector<float> es = edge_coords(c.w), et = edge_coords(c.h);
      // Every s against a few t (and the converse), in an order that mixes edge and inner lanes.
      std::vector<float> s, t;
      for (size_t i = 0; i < es.size(); ++i)
        for (size_t j = 0; j < et.size(); j += 1 + et.size() / 9) s.push_back(es[i]), t.push_back(et[(j + i) % et.size()]);
      for (size_t j = 0; j < et.size(); ++j)
        for (size_t i = 0; i < es.size(); i += 1 + es.size() / 9) s.push_back(es[(i + j) % es.size()]), t.push_back(et[j]);
      const int n = static_cast<int>(s.size()) / 4 * 4;
      for (Filter minf : {Filter::Linear, Filter::LinearMipmapLinear, Filter::LinearMipmapNearest})
        for (Wrap ws : {Wrap::Repeat, Wrap::ClampToEdge})
          for (Wrap wt : {Wrap::Repeat, Wrap::ClampToEdge})
            for (Precision p : {Precision::Exact, Precision::Hardware})
              for (float lod : {0.0f, 1.0f, 2.0f, 3.5f}) {
                tex::Sampler2D smp{.texture = &texture};
                smp.state = {.min_filter = minf, .mag_filter = Filter::Linear, .wrap_s = ws, .wrap_t = wt, .precision = p};
                if (!tex::detail::fast_path_applies(smp)) continue;
                ++fast_runs;
                for (int m : {n, n - 3}) {  // a whole number of quads (per-quad LOD) and not (one LOD)
                  std::vector<float> a(4 * static_cast<size_t>(m)), b(a.size());
                  tex::sample2D(smp, s.data(), t.data(), m, a.data(), lod);
                  tex::detail::sample2D_reference(smp, s.data(), t.data(), m, b.data(), lod);
                  expect_same(a, b, "sample2D at the edges");
                  if (HasFailure()) {
                    ADD_FAILURE() << c.w << "x" << c.h << (mip ? " mipmapped" : "") << " wrap " << int(ws) << "/"
                                  << int(wt) << " lod " << lod;
                    return;
                  }
                }
              }
    }
  EXPECT_GT(fast_runs, 300);
}

TEST(SamplerFast, CubeBilinearPairsAtTheEdgesMatchReference) {
  // As above on cubes of size 1, 2, 3 (CLAMP_TO_EDGE only on the fast path) and 4, 8 (also
  // REPEAT): directions whose face coordinates straddle the face edges, on every face.
  std::mt19937 rng(29);
  for (int size : {1, 2, 3, 4, 8})
    for (bool mip : {false, true}) {
      std::array<tex::Texture2D, 6> faces;
      for (int f = 0; f < 6; ++f) {
        std::vector<uint8_t> d(static_cast<size_t>(size * size * 4));
        for (auto& b : d) b = static_cast<uint8_t>(rng());
        faces[f] = tex::Texture2D(tex::Format::RGBA8, size, size, d);
        if (mip) faces[f].generate_mipmaps();
      }
      const tex::TextureCube cube(faces);
      ASSERT_EQ(cube.packed().back(), 0u);
      size_t texels = 0;
      for (const auto& f : faces) texels += f.packed().size() - 1;
      ASSERT_EQ(cube.packed().size(), texels + 1);
      // Face coordinates sc, tc in [−1, 1] around the texel edges and centres, both ends included.
      std::vector<float> fc;
      for (float e : edge_coords(size))
        if (e >= 0.0f && e <= 1.0f) fc.push_back(2.0f * e - 1.0f);
      std::vector<float> x, y, z;
      for (int face = 0; face < 6; ++face)
        for (size_t i = 0; i < fc.size(); ++i)
          for (size_t j = 0; j < fc.size(); j += 1 + fc.size() / 7) {
            const float ma = face % 2 ? -1.0f : 1.0f, a = fc[i], b = fc[(i + j) % fc.size()];
            float v[3];
            v[face / 2] = ma, v[(face / 2 + 1) % 3] = a, v[(face / 2 + 2) % 3] = b;
            x.push_back(v[0]), y.push_back(v[1]), z.push_back(v[2]);
          }
      const int n = static_cast<int>(x.size()) / 4 * 4;
      for (Filter minf : {Filter::Linear, Filter::LinearMipmapLinear})
        for (Wrap w : {Wrap::Repeat, Wrap::ClampToEdge})
          for (Precision p : {Precision::Exact, Precision::Hardware})
            for (float lod : {0.0f, 1.5f}) {
              tex::SamplerCube smp{.texture = &cube};
              smp.state.min_filter = minf;
              smp.state.mag_filter = Filter::Linear;
              smp.state.precision = p;
              smp.state.wrap_s = smp.state.wrap_t = w;
              ASSERT_EQ(tex::detail::fast_path_applies(smp), w == Wrap::ClampToEdge || size != 3);
              for (int m : {n, n - 1}) {
                std::vector<float> a(4 * static_cast<size_t>(m)), b(a.size());
                tex::sampleCube(smp, x.data(), y.data(), z.data(), m, a.data(), lod);
                tex::detail::sampleCube_reference(smp, x.data(), y.data(), z.data(), m, b.data(), lod);
                expect_same(a, b, "sampleCube at the edges");
                if (HasFailure()) {
                  ADD_FAILURE() << "size " << size << (mip ? " mipmapped" : "") << " wrap " << int(w);
                  return;
                }
              }
            }
    }
}

}  // namespace

namespace {
/// 16 lanes (4 quads) a few texels apart around (s0, t0): the footprint of one 4x4 pixel block
/// under magnification, the batches the fast path reads from a window of rows instead of gathers.
void coherent_batch(std::mt19937& rng, float s0, float t0, float spread, float* s, float* t) {
  std::uniform_real_distribution<float> j(-spread, spread);
  for (int i = 0; i < 16; ++i) s[i] = s0 + j(rng), t[i] = t0 + j(rng);
}
}  // namespace

// Batches whose 16 lanes lie close together (the window path), near every edge of the texture:
// the window's first and last rows outside the level, its columns moved inside it, REPEAT wraps
// inside a batch; random texels, so a wrong row or column shows.
TEST(SamplerFast, CoherentBatchesMatchReference) {
  std::mt19937 rng(21);
  for (const int size : {16, 32, 64})
    for (const tex::Format fmt : {tex::Format::RGB8, tex::Format::RGBA8}) {
      const int bpp = fmt == tex::Format::RGB8 ? 3 : 4;
      std::vector<uint8_t> d(static_cast<size_t>(size) * size * bpp);
      for (auto& b : d) b = static_cast<uint8_t>(rng());
      const tex::Texture2D img(fmt, size, size, d);
      std::uniform_real_distribution<float> u(-0.1f, 1.1f);
      const float edges[] = {0.0f, 1.0f, 0.5f / size, 1.0f - 0.5f / size, 7.5f / size, 1.0f - 15.5f / size};
      for (Filter mag : {Filter::Linear, Filter::Nearest})
        for (Wrap w : {Wrap::Repeat, Wrap::ClampToEdge})
          for (Precision p : {Precision::Exact, Precision::Hardware}) {
            tex::Sampler2D smp{.texture = &img};
            smp.state.min_filter = smp.state.mag_filter = mag;
            smp.state.wrap_s = smp.state.wrap_t = w;
            smp.state.precision = p;
            ASSERT_TRUE(tex::detail::fast_path_applies(smp));
            constexpr int n = 16 * 24;
            std::vector<float> s(n), t(n);
            for (int b = 0; b < n / 16; ++b) {
              const float s0 = b % 3 == 0 ? edges[rng() % 6] : u(rng), t0 = b % 2 == 0 ? edges[rng() % 6] : u(rng);
              coherent_batch(rng, s0, t0, (b % 4 + 0.5f) / size, &s[16 * b], &t[16 * b]);
            }
            std::vector<float> a(4 * n), r(a.size());
            tex::sample2D(smp, s.data(), t.data(), n, a.data());
            tex::detail::sample2D_reference(smp, s.data(), t.data(), n, r.data());
            expect_same(a, r, "sample2D");
            if (HasFailure()) return;
          }
    }
  // Cube maps: directions close together around points of every face, its edges and corners
  // (faces of 8 texels and more read from a window of 4 rows x 8 texels).
  for (const int size : {8, 16, 32, 64}) {
    std::array<tex::Texture2D, 6> faces;
    for (int f = 0; f < 6; ++f) {
      std::vector<uint8_t> d(static_cast<size_t>(size) * size * 3);
      for (auto& b : d) b = static_cast<uint8_t>(rng());
      faces[f] = tex::Texture2D(tex::Format::RGB8, size, size, d);
    }
    const tex::TextureCube cube(faces);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const float edges[] = {-1.0f, 1.0f, -0.999f, 0.999f, 0.0f, 1.0f - 15.0f / size};
    for (Filter mag : {Filter::Linear, Filter::Nearest})
      for (Precision p : {Precision::Exact, Precision::Hardware}) {
        tex::SamplerCube smp{.texture = &cube};
        smp.state.min_filter = smp.state.mag_filter = mag;
        smp.state.precision = p;
        ASSERT_TRUE(tex::detail::fast_path_applies(smp));
        constexpr int n = 16 * 36;
        std::vector<float> x(n), y(n), z(n);
        for (int b = 0; b < n / 16; ++b) {
          const int axis = b % 6;
          const float a0 = b % 3 == 0 ? edges[rng() % 6] : u(rng), b0 = b % 2 == 0 ? edges[rng() % 6] : u(rng);
          float* sc = axis / 2 == 0 ? &y[16 * b] : &x[16 * b];
          float* tc = axis / 2 == 2 ? &y[16 * b] : &z[16 * b];
          float* ma = axis / 2 == 0 ? &x[16 * b] : axis / 2 == 1 ? &y[16 * b] : &z[16 * b];
          coherent_batch(rng, a0, b0, (b % 4 + 0.5f) / size, sc, tc);
          for (int i = 0; i < 16; ++i) ma[i] = axis % 2 ? -1.0f : 1.0f;
        }
        std::vector<float> a(4 * n), r(a.size());
        tex::sampleCube(smp, x.data(), y.data(), z.data(), n, a.data());
        tex::detail::sampleCube_reference(smp, x.data(), y.data(), z.data(), n, r.data(), 0.0f);
        expect_same(a, r, "sampleCube");
        if (HasFailure()) return;
      }
  }
}
