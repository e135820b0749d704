// Clipping: behind the eye, w -> 0, near/far, guard band, huge and random triangles.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "test_util.h"

using namespace testutil;
using cgp::RasterState;
using cgp::Topology;

namespace {

/// GL perspective: fovy 90, aspect 1, near 0.1, far 100. Eye-space point -> clip vertex.
Vertex project(double x, double y, double z, F4 a0) {
  const double n = 0.1, f = 100.0;
  const double zc = -(f + n) / (f - n) * z - 2.0 * f * n / (f - n);
  return testprog::vtx(static_cast<float>(x), static_cast<float>(y), static_cast<float>(zc), static_cast<float>(-z), a0);
}

}  // namespace

TEST(Clipping, GroundPlaneReachingBehindTheEye) {
  // Quad on y = -1 from z = -50 to z = +10 (two vertices behind the eye, w < 0), 100 wide.
  const int W = 128, H = 128;
  cgp::Framebuffer fb(W, H, {.float_color = true});
  RasterState st;
  st.topology = Topology::Quads;
  const double X = 100.0;
  auto attr = [](double x, double z) { return F4(static_cast<float>(x), static_cast<float>(z), 0.0f, 1.0f); };
  std::vector<Vertex> v = {project(-X, -1, 10, attr(-X, 10)), project(X, -1, 10, attr(X, 10)),
                           project(X, -1, -50, attr(X, -50)), project(-X, -1, -50, attr(-X, -50))};
  const auto s = draw<testprog::InterpFP>(fb, st, v);
  EXPECT_EQ(s.triangles_clipped, 2u);
  int checked = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double nx = 2.0 * (x + 0.5) / W - 1.0, ny = 2.0 * (y + 0.5) / H - 1.0;
      // Ray t * (nx, ny, -1) meets y = -1 at t = -1/ny (ny < 0): z = 1/ny, x = -nx/ny.
      const bool hit = ny < 0.0 && 1.0 / ny > -50.0 && std::fabs(nx / ny) < X;
      const bool clear_cut = std::fabs(ny - (-1.0 / 50.0)) > 2.0 / H;
      if (!clear_cut) continue;
      ASSERT_EQ(px(fb, x, y)[3] == 255, hit) << x << "," << y;
      if (hit && ny < -0.1) {
        const float* c = fb.rgba32f() + (y * fb.pitch() + x) * 4;
        const double ex = -nx / ny, ez = 1.0 / ny;
        // Tolerance: float rounding, plus moving the geometry by two 1/256-pixel snapping steps
        // (d/dnx, d/dny of the analytic values times the NDC size of two sub-pixel steps).
        const double snap = 2.0 * 2.0 / (W * 256.0);
        const double tx = 1e-5 * std::fabs(ex) + snap * (std::fabs(1.0 / ny) + std::fabs(nx / (ny * ny)));
        const double tz = 1e-5 * std::fabs(ez) + snap * std::fabs(1.0 / (ny * ny));
        EXPECT_NEAR(c[0], ex, tx) << x << "," << y;
        EXPECT_NEAR(c[1], ez, tz) << x << "," << y;
        EXPECT_LT(tz, 1e-2 * std::fabs(ez));  // still a meaningful check
        ++checked;
      }
    }
  EXPECT_GT(checked, 1000);
}

TEST(Clipping, HugeTrianglesCoverTheViewportWithCorrectVaryings) {
  for (double scale : {1e4, 1e6, 1e8}) {
    const int W = 200, H = 150;
    cgp::Framebuffer fb(W, H, {.float_color = true});
    const float s = static_cast<float>(scale);
    // Vertex attribute = its clip x, y (w = 1: affine), so a pixel gets its own NDC position.
    std::vector<Vertex> v = {testprog::vtx(-s, -s, 0, 1, F4(-s, -s, 0, 1)), testprog::vtx(s, -s, 0, 1, F4(s, -s, 0, 1)),
                             testprog::vtx(0, s, 0, 1, F4(0, s, 0, 1))};
    const auto st = draw<testprog::InterpFP>(fb, RasterState{}, v);
    EXPECT_EQ(st.triangles_clipped, 1u);
    EXPECT_EQ(st.fragments_passed_depth, static_cast<uint64_t>(W * H)) << scale;
    for (int y = 0; y < H; y += 7)
      for (int x = 0; x < W; x += 11) {
        const float* c = fb.rgba32f() + (y * fb.pitch() + x) * 4;
        ASSERT_NEAR(c[0], 2.0 * (x + 0.5) / W - 1.0, 1e-4) << scale << " " << x << "," << y;
        ASSERT_NEAR(c[1], 2.0 * (y + 0.5) / H - 1.0, 1e-4) << scale << " " << x << "," << y;
      }
  }
}

TEST(Clipping, NearAndFarPlanes) {
  const int W = 128, H = 32;
  for (bool far : {true, false}) {
    cgp::Framebuffer fb(W, H);
    // z_ndc linear in x from z_left to z_right (w = 1).
    const float zl = far ? -0.5f : -2.0f, zr = far ? 2.0f : 0.5f;
    RasterState st;
    st.topology = Topology::Quads;
    const auto s = draw<testprog::FlatFP>(fb, st, {testprog::vtx(-1, -1, zl, 1), testprog::vtx(1, -1, zr, 1),
                                                   testprog::vtx(1, 1, zr, 1), testprog::vtx(-1, 1, zl, 1)});
    EXPECT_GT(s.triangles_clipped, 0u);
    const double xcut = -1.0 + 2.0 * ((far ? 1.0 : -1.0) - zl) / (zr - zl);  // NDC x where z = +-1
    for (int x = 0; x < W; ++x) {
      const double nx = 2.0 * (x + 0.5) / W - 1.0;
      if (std::fabs(nx - xcut) < 2.0 / W) continue;
      const bool inside = far ? nx < xcut : nx > xcut;
      EXPECT_EQ(lit(fb, x, 16), inside) << far << " " << x;
    }
  }
}

TEST(Clipping, WNearZeroAndAtZeroNeverBreaks) {
  cgp::Framebuffer fb(64, 64, {.float_color = true});
  const F4 a(0.5f);
  std::vector<Vertex> v = {
      testprog::vtx(0.5f, 0.5f, 0, 1e-30f, a), testprog::vtx(-1, -1, 0, 1, a), testprog::vtx(1, -1, 0, 1, a),
      testprog::vtx(0, 0, 0, 0, a),            testprog::vtx(-1, -1, 0, 1, a), testprog::vtx(1, -1, 0, 1, a),
      testprog::vtx(0, 0, 0, 0, a),            testprog::vtx(0, 0, 0, 0, a),   testprog::vtx(0, 0, 0, 0, a),
      testprog::vtx(1e-38f, 0, 0, 1e-38f, a),  testprog::vtx(-1, 1, 0, 1, a),  testprog::vtx(-1, -1, 0, -1e-30f, a)};
  const auto s = draw<testprog::InterpFP>(fb, RasterState{}, v);
  EXPECT_EQ(s.triangles_in, 4u);
  const std::vector<float> f = fb.rgba32f_image();
  const std::vector<uint8_t> c = fb.rgba8_image();
  for (int i = 0; i < 64 * 64 * 4; ++i) ASSERT_TRUE(std::isfinite(f[i])) << i;
  for (int i = 0; i < 64 * 64; ++i) {
    if (c[i * 4 + 3]) {
      ASSERT_EQ(f[i * 4], 0.5f) << i;
    }
  }
  EXPECT_GT(s.fragments_passed_depth, 0u);
}

TEST(Clipping, RandomTrianglesStayInsideTheirAttributeRange) {
  // Perspective-correct interpolation is a convex combination: with attributes in [0, 1] every
  // written value must be finite and in [0, 1] (up to rounding), whatever the positions.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f), um(-1.0f, 1.0f);
  std::uniform_int_distribution<int> e(-40, 40);
  auto coord = [&] { return um(rng) * std::ldexp(1.0f, e(rng)); };
  const int W = 96, H = 80;
  cgp::Framebuffer fb(W, H, {.float_color = true});
  fb.clear({0, 0, 0, 0});
  std::vector<Vertex> v;
  for (int i = 0; i < 3 * 3000; ++i) {
    float w = coord();
    if (i % 7 == 0) w = 0.0f;
    if (i % 11 == 0) w = std::fabs(w);
    v.push_back(testprog::vtx(coord(), coord(), coord(), w, F4(u01(rng), u01(rng), u01(rng), u01(rng))));
  }
  for (cgp::LaneMode lanes : {cgp::LaneMode::Scalar, cgp::LaneMode::Simd}) {
    const auto s = draw<testprog::InterpFP>(fb, RasterState{}, v, {}, {}, lanes);
    EXPECT_EQ(s.triangles_in, 3000u);
    EXPECT_GT(s.triangles_clipped, 0u);
    const std::vector<float> f = fb.rgba32f_image();
    for (int i = 0; i < W * H * 4; ++i) {
      const float c = f[i];
      ASSERT_TRUE(std::isfinite(c)) << i;
      ASSERT_GE(c, -1e-3f) << i;
      ASSERT_LE(c, 1.0f + 1e-3f) << i;
    }
  }
}

TEST(Clipping, ViewportScissorsEvenHugeTriangles) {
  cgp::Framebuffer fb(128, 128);
  RasterState st;
  st.viewport = {32, 16, 64, 32, 0.0f, 1.0f};
  draw<testprog::FlatFP>(fb, st, {testprog::vtx(-1e5f, -1e5f, 0, 1), testprog::vtx(1e5f, -1e5f, 0, 1),
                                  testprog::vtx(0, 1e5f, 0, 1)});
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      ASSERT_EQ(lit(fb, x, y), x >= 32 && x < 96 && y >= 16 && y < 48) << x << "," << y;
  // A viewport partly outside the framebuffer.
  cgp::Framebuffer fb2(100, 60);
  st.viewport = {-30, 20, 200, 100, 0.0f, 1.0f};
  draw<testprog::FlatFP>(fb2, st, {testprog::vtx(-3, -3, 0, 1), testprog::vtx(3, -3, 0, 1), testprog::vtx(0, 3, 0, 1)});
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 100; ++x) ASSERT_EQ(lit(fb2, x, y), y >= 20) << x << "," << y;
}
