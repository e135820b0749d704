// Interpolation, determinism across threads and lane modes, explain(), dumps, counters.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "pipeline/counters.h"
#include "test_util.h"

using namespace testutil;
using cgp::LaneMode;
using cgp::RasterState;
using cgp::Topology;

TEST(Interpolation, PerspectiveCorrectMatchesRayPlaneIntersection) {
  const int W = 256, H = 256;
  // Window positions (dyadic) and clip w (powers of two) make the snapped vertices exact.
  // Projection: x_c = x_e, y_c = y_e, w_c = -z_e, so the eye-space vertex is (x_c, y_c, -w).
  const double wx[3] = {12.25, 240.5, 100.0}, wy[3] = {20.0, 60.75, 250.5}, ww[3] = {1.0, 4.0, 2.0};
  const std::array<double, 4> attr[3] = {{1.0, 2.0, 1.5, 1.25}, {2.0, 1.0, 1.25, 1.75}, {1.5, 1.5, 2.0, 1.0}};
  cgp::Framebuffer fb(W, H, {.float_color = true});
  std::vector<Vertex> v;
  double P[3][3];
  for (int i = 0; i < 3; ++i) {
    const F4 a(static_cast<float>(attr[i][0]), static_cast<float>(attr[i][1]), static_cast<float>(attr[i][2]),
               static_cast<float>(attr[i][3]));
    v.push_back(win(fb, wx[i], wy[i], 0.0f, static_cast<float>(ww[i]), a));
    P[i][0] = v.back().position.x;
    P[i][1] = v.back().position.y;
    P[i][2] = -ww[i];
  }
  draw<testprog::InterpFP>(fb, RasterState{}, v);
  auto sub = [](const double* a, const double* b, double* r) {
    for (int k = 0; k < 3; ++k) r[k] = a[k] - b[k];
  };
  auto cross = [](const double* a, const double* b, double* r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  };
  auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  double e1[3], e2[3], nrm[3];
  sub(P[1], P[0], e1);
  sub(P[2], P[0], e2);
  cross(e1, e2, nrm);
  int checked = 0, differs_from_affine = 0;
  for (int y = 0; y < H; y += 3)
    for (int x = 0; x < W; x += 3) {
      if (fb.rgba8()[(y * fb.pitch() + x) * 4 + 3] == 0) continue;
      // Ray from the eye through the pixel centre: d = (ndc_x, ndc_y, -1).
      const double d[3] = {2.0 * (x + 0.5) / W - 1.0, 2.0 * (y + 0.5) / H - 1.0, -1.0};
      const double t = dot(nrm, P[0]) / dot(nrm, d);
      const double Q[3] = {t * d[0], t * d[1], t * d[2]};
      double q0[3], c1[3], c2[3];
      sub(Q, P[0], q0);
      cross(q0, e2, c1);
      cross(e1, q0, c2);
      const double l1 = dot(c1, nrm) / dot(nrm, nrm), l2 = dot(c2, nrm) / dot(nrm, nrm), l0 = 1.0 - l1 - l2;
      for (int c = 0; c < 4; ++c) {
        const double expect = l0 * attr[0][c] + l1 * attr[1][c] + l2 * attr[2][c];
        const float got = fb.rgba32f()[(y * fb.pitch() + x) * 4 + c];
        ASSERT_NEAR(got, expect, 1e-5 * std::fabs(expect)) << x << "," << y << " c" << c;
      }
      // Affine (screen-space) interpolation would be wrong by far more than the tolerance.
      double b[3];
      {
        const double px = x + 0.5, py = y + 0.5;
        const double A = (wx[1] - wx[0]) * (wy[2] - wy[0]) - (wx[2] - wx[0]) * (wy[1] - wy[0]);
        b[1] = ((px - wx[0]) * (wy[2] - wy[0]) - (wx[2] - wx[0]) * (py - wy[0])) / A;
        b[2] = ((wx[1] - wx[0]) * (py - wy[0]) - (px - wx[0]) * (wy[1] - wy[0])) / A;
        b[0] = 1.0 - b[1] - b[2];
      }
      const double affine = b[0] * attr[0][0] + b[1] * attr[1][0] + b[2] * attr[2][0];
      differs_from_affine += std::fabs(affine - fb.rgba32f()[(y * fb.pitch() + x) * 4]) > 1e-2;
      ++checked;
    }
  EXPECT_GT(checked, 1500);
  EXPECT_GT(differs_from_affine, checked / 4);
}

namespace {

/// A non-trivial scene: overlapping random triangles at varying depth and w.
std::vector<Vertex> random_scene(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.3f, 1.3f), uw(0.5f, 3.0f), ua(-1.0f, 1.0f), uz(-0.95f, 0.95f);
  std::vector<Vertex> v;
  for (int i = 0; i < n; ++i) {
    const float cx = u(rng), cy = u(rng), r = 0.05f + 0.4f * std::fabs(ua(rng));
    for (int k = 0; k < 3; ++k) {
      const float w = uw(rng);
      v.push_back(testprog::vtx((cx + r * ua(rng)) * w, (cy + r * ua(rng)) * w, uz(rng) * w, w,
                                F4(ua(rng), ua(rng), ua(rng), ua(rng)), F4(ua(rng), ua(rng), ua(rng), 0.0f)));
    }
  }
  return v;
}

struct Result {
  uint64_t hash;
  std::vector<float> f;
  cgp::FrameStats stats;
};

Result render(int threads, LaneMode lanes, int W = 300, int H = 220) {
  cgp::Framebuffer fb(W, H, {.depth = true, .float_color = true});
  fb.clear({0.1f, 0.3f, 0.6f, 0.0f}, 1.0f);
  RasterState st;
  st.depth_test = true;
  st.depth_func = cgp::CompareFunc::LEqual;
  cgp::ThreadPool pool(threads);
  const auto v = random_scene(400, 99);
  cgp::FrameStats s;
  cgp::DrawOptions o{threads ? &pool : nullptr, lanes, &s, nullptr};
  for (int i = 0; i < 4; ++i)  // several draws sharing the framebuffer
    cgp::Pipeline<testprog::PassVP, testprog::FancyFP>::draw(
        fb, st, std::span<const Vertex>(v).subspan(i * 300, 300), {}, {}, {2.5f + i}, o);
  Result r{fb.hash(), fb.rgba32f_image(), s};
  return r;
}

}  // namespace

TEST(Determinism, SameImageForAnyThreadCount) {
  const Result ref = render(0, LaneMode::Simd);
  EXPECT_GT(ref.stats.fragments_passed_depth, 20000u);
  for (int t : {1, 2, 3, 8}) {
    const Result r = render(t, LaneMode::Simd);
    EXPECT_EQ(r.hash, ref.hash) << t << " threads";
    EXPECT_EQ(std::memcmp(r.f.data(), ref.f.data(), r.f.size() * sizeof(float)), 0) << t;
    EXPECT_EQ(r.stats.fragments_passed_depth, ref.stats.fragments_passed_depth);
    EXPECT_EQ(r.stats.quads, ref.stats.quads);
  }
}

// A draw of at least kParallelVertexMin vertices runs its vertex program over the pool in
// consecutive parts (2,586 vertices: 8 unequal parts at 2 threads, 10 at 3 and 8): the same image
// and counters as inline, for any thread count.
TEST(Determinism, AVertexArrayTransformedOverThePoolGivesTheSameBits) {
  const int tris = static_cast<int>(cgp::kParallelVertexMin / 3 + 2 * cgp::kVertexPartMin + 9);
  const auto v = random_scene(tris, 17);
  ASSERT_GE(v.size(), cgp::kParallelVertexMin);
  ASSERT_EQ(v.size(), 2586u);
  const auto draw = [&](int threads) {
    cgp::Framebuffer fb(200, 160, {.depth = true, .float_color = true});
    fb.clear({0.1f, 0.3f, 0.6f, 0.0f}, 1.0f);
    RasterState st;
    st.depth_test = true;
    cgp::ThreadPool pool(threads);
    cgp::FrameStats s;
    cgp::DrawOptions o{threads ? &pool : nullptr, LaneMode::Simd, &s, nullptr};
    cgp::Pipeline<testprog::PassVP, testprog::FancyFP>::draw(fb, st, v, {}, {}, {0.5f}, o);
    return Result{fb.hash(), fb.rgba32f_image(), s};
  };
  const Result ref = draw(0);
  EXPECT_EQ(ref.stats.triangles_in, static_cast<uint64_t>(tris));
  EXPECT_GT(ref.stats.fragments_passed_depth, 10000u);
  for (int t : {2, 3, 8}) {
    const Result r = draw(t);
    EXPECT_EQ(r.hash, ref.hash) << t << " threads";
    EXPECT_EQ(std::memcmp(r.f.data(), ref.f.data(), r.f.size() * sizeof(float)), 0) << t;
    EXPECT_EQ(r.stats.triangles_in, ref.stats.triangles_in);
    EXPECT_EQ(r.stats.triangles_clipped, ref.stats.triangles_clipped);
    EXPECT_EQ(r.stats.triangles_outside, ref.stats.triangles_outside);
    EXPECT_EQ(r.stats.quads, ref.stats.quads);
    EXPECT_EQ(r.stats.fragments_passed_depth, ref.stats.fragments_passed_depth);
  }
}

// A draw of at least kParallelSetupMin triangles is clipped, set up and binned over the pool in
// parts, then merged: the same image, depth and counters as the caller's setup, for any thread
// count. The triangles include every kind setup sorts out (culled back faces, clipped ones across
// the near plane and w = 0, ones wholly outside, degenerate ones, bad indices) and, every 7th,
// a repeat of the one before at the same depth in another colour, which with LEQUAL must land
// after it: a tile listing two triangles out of submission order shows.
TEST(Determinism, ASetupOverThePoolGivesTheSameBitsAsTheCallers) {
  const int tris = static_cast<int>(cgp::kParallelSetupMin + 3 * cgp::kSetupPartMin + 123);
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> u(-1.2f, 1.2f), uw(0.5f, 3.0f), ua(-1.0f, 1.0f), uz(-0.9f, 0.9f);
  std::vector<Vertex> v;
  std::vector<uint32_t> idx;
  for (int i = 0; i < tris; ++i) {
    const auto first = static_cast<uint32_t>(v.size());
    if (i % 7 == 6) {  // the previous triangle again, in another colour
      for (int k = 0; k < 3; ++k) {
        Vertex c = v[first - 3 + static_cast<uint32_t>(k)];  // every triangle has 3 vertices of its own
        c.a0 = F4(ua(rng), ua(rng), ua(rng), 1.0f);
        v.push_back(c);
      }
    } else {
      const float cx = u(rng), cy = u(rng), r = 0.02f + 0.15f * std::fabs(ua(rng));
      for (int k = 0; k < 3; ++k) {
        float w = uw(rng), z = uz(rng) * w;
        if (i % 11 == 3 && k == 0) z = -1.5f * w;  // in front of the near plane: clipped
        if (i % 13 == 5 && k == 1) w = -0.5f;      // behind the eye: clipped at w = 0
        if (i % 17 == 9) z = 2.0f * w;             // wholly beyond the far plane
        v.push_back(testprog::vtx((cx + r * ua(rng)) * w, (cy + r * ua(rng)) * w, z, w,
                                  F4(ua(rng), ua(rng), ua(rng), ua(rng)), F4(ua(rng), ua(rng), ua(rng), 0.0f)));
      }
      if (i % 19 == 4) v.back() = v[first];  // two equal vertices: degenerate
    }
    idx.insert(idx.end(), {first, first + 1, first + 2});
    if (i % 101 == 50) idx.back() = 0x7FFFFFFFu;  // past the vertex array
  }
  ASSERT_GE(idx.size() / 3, cgp::kParallelSetupMin);
  const int W = 320, H = 200;
  struct Out {
    Result r;
    std::vector<float> depth;
  };
  const auto draw = [&](int threads) {
    cgp::Framebuffer fb(W, H, {.depth = true, .float_color = true});
    fb.clear({0.1f, 0.3f, 0.6f, 0.0f}, 1.0f);
    RasterState st;
    st.depth_test = true;
    st.depth_func = cgp::CompareFunc::LEqual;
    st.cull = cgp::CullFace::Back;
    cgp::ThreadPool pool(threads);
    cgp::FrameStats s;
    cgp::DrawOptions o{threads ? &pool : nullptr, LaneMode::Simd, &s, nullptr};
    cgp::Pipeline<testprog::PassVP, testprog::FancyFP>::draw(fb, st, v, idx, {}, {0.5f}, o);
    return Out{Result{fb.hash(), fb.rgba32f_image(), s},
               fb.depth_image()};
  };
  const Out ref = draw(0);
  const cgp::FrameStats& a = ref.r.stats;
  EXPECT_EQ(a.triangles_in, static_cast<uint64_t>(tris));
  EXPECT_GT(a.triangles_culled, static_cast<uint64_t>(tris) / 4);
  EXPECT_GT(a.triangles_clipped, static_cast<uint64_t>(tris) / 20);
  EXPECT_GT(a.triangles_outside, static_cast<uint64_t>(tris) / 40);
  EXPECT_GT(a.triangles_degenerate, static_cast<uint64_t>(tris) / 40);
  EXPECT_GE(a.triangles_bad_index, static_cast<uint64_t>(tris) / 101);
  EXPECT_GT(a.fragments_passed_depth, 20000u);
  for (int t : {1, 2, 3, 8}) {
    const Out o = draw(t);
    const cgp::FrameStats& b = o.r.stats;
    EXPECT_EQ(o.r.hash, ref.r.hash) << t << " threads";
    EXPECT_EQ(std::memcmp(o.r.f.data(), ref.r.f.data(), o.r.f.size() * sizeof(float)), 0) << t;
    EXPECT_EQ(std::memcmp(o.depth.data(), ref.depth.data(), o.depth.size() * sizeof(float)), 0) << t;
    EXPECT_EQ(b.triangles_in, a.triangles_in) << t;
    EXPECT_EQ(b.triangles_culled, a.triangles_culled) << t;
    EXPECT_EQ(b.triangles_clipped, a.triangles_clipped) << t;
    EXPECT_EQ(b.triangles_outside, a.triangles_outside) << t;
    EXPECT_EQ(b.triangles_degenerate, a.triangles_degenerate) << t;
    EXPECT_EQ(b.triangles_bad_index, a.triangles_bad_index) << t;
    EXPECT_EQ(b.tiles_empty, a.tiles_empty) << t;
    EXPECT_EQ(b.tiles_partial, a.tiles_partial) << t;
    EXPECT_EQ(b.blocks4_partial, a.blocks4_partial) << t;
    EXPECT_EQ(b.quads, a.quads) << t;
    EXPECT_EQ(b.fragments_passed_depth, a.fragments_passed_depth) << t;
  }
}

// A draw reuses its thread's working memory from the previous draw (DrawScratch): a small draw
// after a large one, on one thread, must give what the same draw gives on a thread that never drew.
TEST(Determinism, ADrawAfterALargerDrawEqualsTheSameDrawOnAFreshThread) {
  const auto small = [](int threads) {
    cgp::Framebuffer fb(70, 50, {.depth = true, .float_color = true});
    fb.clear({0.2f, 0.1f, 0.0f, 1.0f}, 1.0f);
    RasterState st;
    st.depth_test = true;
    cgp::ThreadPool pool(threads);
    const auto v = random_scene(90, 5);
    cgp::FrameStats s;
    cgp::DrawOptions o{threads ? &pool : nullptr, LaneMode::Simd, &s, nullptr};
    cgp::Pipeline<testprog::PassVP, testprog::FancyFP>::draw(fb, st, v, {}, {}, {1.5f}, o);
    return Result{fb.hash(), fb.rgba32f_image(), s};
  };
  for (int threads : {0, 2}) {
    Result fresh;
    std::thread([&] { fresh = small(threads); }).join();
    EXPECT_GT(fresh.stats.fragments_shaded, 500u);
    const Result large = render(threads, LaneMode::Simd);  // 4 draws of 300 triangles at 300x220
    EXPECT_GT(large.stats.fragments_shaded, 20u * fresh.stats.fragments_shaded);
    for (int again = 0; again < 2; ++again) {
      const Result r = small(threads);
      EXPECT_EQ(r.hash, fresh.hash) << threads << " threads, after " << again << " small draws";
      EXPECT_EQ(std::memcmp(r.f.data(), fresh.f.data(), r.f.size() * sizeof(float)), 0) << threads;
      EXPECT_EQ(r.stats.triangles_in, fresh.stats.triangles_in);
      EXPECT_EQ(r.stats.quads, fresh.stats.quads);
      EXPECT_EQ(r.stats.fragments_passed_depth, fresh.stats.fragments_passed_depth);
      EXPECT_EQ(r.stats.tiles_partial + r.stats.tiles_full, fresh.stats.tiles_partial + fresh.stats.tiles_full);
    }
  }
}

TEST(TileOrder, OnePartPerThreadEachItsTilesToShadeThenItsTilesToClear) {
  std::vector<uint8_t> is_active;
  std::vector<uint32_t> idle, out{7u};
  const std::vector<uint32_t> active{1, 2, 5, 6, 9, 10};
  cgp::detail::order_tiles(active, 0, 3, is_active, idle, out);  // no clear: the tiles to shade
  EXPECT_EQ(out, active);
  // 12 tiles, 6 to shade, 6 to clear, 2 threads: {1 2 5, 0 3 4} {6 9 10, 7 8 11}.
  cgp::detail::order_tiles(active, 12, 2, is_active, idle, out);
  EXPECT_EQ(out, (std::vector<uint32_t>{1, 2, 5, 0, 3, 4, 6, 9, 10, 7, 8, 11}));
  for (uint32_t t = 0; t < 12; ++t)
    EXPECT_EQ(is_active[t], std::count(active.begin(), active.end(), t)) << t;
  cgp::detail::order_tiles(active, 12, 1, is_active, idle, out);  // inline: shade, then clear
  EXPECT_EQ(out, (std::vector<uint32_t>{1, 2, 5, 6, 9, 10, 0, 3, 4, 7, 8, 11}));
  std::mt19937 rng(5);
  for (uint32_t all : {1u, 17u, 1024u, 1031u})
    for (int S : {1, 2, 3, 16}) {
      std::vector<uint32_t> act;
      for (uint32_t t = 0; t < all; ++t)
        if (rng() % 3 != 0) act.push_back(t);
      cgp::detail::order_tiles(act, all, S, is_active, idle, out);
      ASSERT_EQ(out.size(), all) << all << " " << S;
      // Part s begins within one entry of thread s's home range, and every part holds its tiles to
      // shade before its tiles to clear (each in row-major order).
      size_t pos = 0;
      for (int s = 0; s < S; ++s) {
        const int home = cgp::ThreadPool::home_begin(static_cast<int>(all), S, s);
        EXPECT_LE(std::abs(static_cast<int>(pos) - home), 1) << all << " " << S << " " << s;
        const int na = cgp::ThreadPool::home_begin(static_cast<int>(act.size()), S, s + 1) -
                       cgp::ThreadPool::home_begin(static_cast<int>(act.size()), S, s);
        const int ni = cgp::ThreadPool::home_begin(static_cast<int>(idle.size()), S, s + 1) -
                       cgp::ThreadPool::home_begin(static_cast<int>(idle.size()), S, s);
        for (int k = 0; k < na + ni; ++k) {
          ASSERT_EQ(is_active[out[pos + k]], k < na ? 1 : 0) << all << " " << S << " " << s << " " << k;
          if (k > 0 && k != na) {
            ASSERT_LT(out[pos + k - 1], out[pos + k]);
          }
        }
        pos += static_cast<size_t>(na + ni);
      }
      std::sort(out.begin(), out.end());
      for (uint32_t t = 0; t < all; ++t) ASSERT_EQ(out[t], t) << "every tile once: " << all << " " << S;
    }
}

TEST(Determinism, ScalarAndSimdLanesAreBitIdentical) {
  const Result a = render(0, LaneMode::Scalar), b = render(2, LaneMode::Simd);
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_EQ(std::memcmp(a.f.data(), b.f.data(), a.f.size() * sizeof(float)), 0);
  EXPECT_EQ(a.stats.quads, b.stats.quads);
  EXPECT_EQ(a.stats.helper_lanes, b.stats.helper_lanes);
  int differs = 0;  // the scene is non-trivial: colours vary across the image
  for (size_t i = 4; i < a.f.size(); i += 4) differs += a.f[i] != a.f[0];
  EXPECT_GT(differs, 10000);
}

TEST(Explain, ListsOnlyTheVaryingsTheFragmentProgramReads) {
  cgp::Framebuffer fb(400, 300, {.depth = true});
  RasterState st;
  st.depth_test = true;
  st.cull = cgp::CullFace::Back;
  const auto e = cgp::Pipeline<testprog::PassVP, testprog::OneVaryingFP>::explain(st, fb, LaneMode::Scalar);
  EXPECT_EQ(e.interpolated_floats, 3);
  ASSERT_EQ(e.varyings.size(), 1u);
  EXPECT_EQ(e.varyings[0], "lightDir (TEXCOORD1, 3 floats)");
  EXPECT_EQ(e.lane_width, 4);
  auto has = [&](const std::vector<std::string>& v, const std::string& s) {
    for (const auto& x : v)
      if (x.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has(e.stages, "depth test"));
  EXPECT_TRUE(has(e.stages, "culling"));
  EXPECT_TRUE(has(e.buffers, "color RGBA8 400x300"));
  EXPECT_TRUE(has(e.buffers, "depth D32F 400x300"));
  EXPECT_NE(e.to_json().find("\"interpolated_floats\": 3"), std::string::npos);
  EXPECT_NE(e.to_text().find("lightDir"), std::string::npos);
  const auto f = cgp::Pipeline<testprog::PassVP, testprog::FlatFP>::explain(RasterState{}, cgp::Framebuffer(8, 8));
  EXPECT_EQ(f.interpolated_floats, 0);
  EXPECT_TRUE(f.varyings.empty());
  EXPECT_FALSE(has(f.stages, "depth test"));
  EXPECT_FALSE(has(f.stages, "culling"));
  EXPECT_FALSE(has(f.stages, "interpolation"));
  EXPECT_EQ(f.lane_width, cg::kNativeLanes);
  const auto g = cgp::Pipeline<testprog::PassVP, testprog::FancyFP>::explain(RasterState{}, fb);
  EXPECT_EQ(g.interpolated_floats, 7);
}

TEST(Dumps, VaryingsAndRecordsForWrittenPixelsOnly) {
  const int W = 64, H = 64;
  for (int threads : {0, 2}) {
    cgp::Framebuffer fb(W, H, {.depth = true, .float_color = true});
    fb.clear({0, 0, 0, 0}, 1.0f);
    RasterState st;
    st.depth_test = true;
    cgp::ThreadPool pool(threads);
    cgp::DumpBuffers d;
    d.requested = {"v_times_2", "nothing", "v", "depth"};
    cgp::FrameStats s1, s2;
    const std::vector<Vertex> v = {win(fb, 3, 3, 0.2f, 1, F4(0.1f, 0.2f, 0.3f, 0.4f)),
                                   win(fb, 60, 10, -0.4f, 2, F4(0.9f, 0.1f, 0.5f, 0.6f)),
                                   win(fb, 20, 61, 0.6f, 1, F4(0.3f, 0.8f, 0.7f, 0.9f))};
    cgp::Pipeline<testprog::PassVP, testprog::InterpFP>::draw(fb, st, v, {}, {}, {}, {&pool, LaneMode::Simd, &s1, &d});
    ASSERT_EQ(d.buffers.size(), 3u);
    EXPECT_EQ(d.buffers[0].name, "v_times_2");
    EXPECT_EQ(d.buffers[0].components, 2);
    EXPECT_EQ(d.buffers[1].name, "v");
    EXPECT_EQ(d.buffers[1].components, 4);
    EXPECT_EQ(d.buffers[2].name, "depth");
    int written = 0;
    const std::vector<uint8_t> c8 = fb.rgba8_image();
    const std::vector<float> c32 = fb.rgba32f_image(), z = fb.depth_image();
    for (int p = 0; p < W * H; ++p) {
      const bool w = c8[p * 4 + 3] != 0;
      written += w;
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(d.buffers[1].data[p * 4 + c], w ? c32[p * 4 + c] : 0.0f) << p;
      for (int c = 0; c < 2; ++c)
        ASSERT_EQ(d.buffers[0].data[p * 2 + c], w ? 2.0f * c32[p * 4 + c] : 0.0f) << p;
      ASSERT_EQ(d.buffers[2].data[p], z[p]);
    }
    EXPECT_EQ(static_cast<uint64_t>(written), s1.fragments_passed_depth);
    EXPECT_GT(written, 1000);
    // Dumping changes nothing else.
    cgp::Framebuffer fb2(W, H, {.depth = true, .float_color = true});
    fb2.clear({0, 0, 0, 0}, 1.0f);
    cgp::Pipeline<testprog::PassVP, testprog::InterpFP>::draw(fb2, st, v, {}, {}, {}, {&pool, LaneMode::Simd, &s2, nullptr});
    EXPECT_EQ(fb.hash(), fb2.hash());
    EXPECT_EQ(s1.quads, s2.quads);
  }
}

namespace {
/// Counts its lanes on texture unit 2, as a texture unit would.
struct CountingFP {
  struct Uniforms {};
  template <class L>
  struct Input {
    static constexpr auto bindings() { return std::tuple<>{}; }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>&, const Uniforms&, Ctx&) {
    cgp::thread_texture_counters().calls[2] += cg::lanes_v<L>;
    cgp::thread_texture_counters().texels[2] += 4 * cg::lanes_v<L>;
    return cg::float4_t<L>(1.0f);
  }
};
}  // namespace

TEST(Stats, CountersAreConsistent) {
  for (LaneMode lanes : {LaneMode::Scalar, LaneMode::Simd})
    for (int threads : {0, 2}) {
      cgp::Framebuffer fb(256, 256);
      cgp::ThreadPool pool(threads);
      RasterState st;
      st.topology = Topology::Quads;
      const auto s = draw<CountingFP>(fb, st, {win(fb, 0, 0), win(fb, 256, 0), win(fb, 256, 256), win(fb, 0, 256)}, {},
                                      {}, lanes, &pool);
      EXPECT_EQ(s.triangles_in, 2u);
      EXPECT_EQ(s.fragments_passed_depth, 65536u);
      EXPECT_EQ(s.fragments_shaded, 65536u);
      EXPECT_GT(s.helper_lanes, 0u);  // partial quads along the diagonal
      EXPECT_EQ(s.fragments_shaded + s.helper_lanes, 4 * s.quads);
      EXPECT_GT(s.blocks16_full, 0u);
      EXPECT_GT(s.blocks16_partial, 0u);
      EXPECT_GT(s.blocks4_partial, 0u);
      EXPECT_GT(s.tiles_full, 0u);
      EXPECT_GT(s.tiles_partial, 0u);
      EXPECT_GE(s.texture_calls[2], 4 * s.quads);  // padding lanes of the last batch may add
      EXPECT_EQ(s.texel_fetches[2], 4 * s.texture_calls[2]);
      EXPECT_EQ(s.texture_calls[1], 0u);
      EXPECT_GE(s.ms_raster_shade, 0.0);
    }
}
