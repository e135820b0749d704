// Fill rule, coverage, degenerate input, culling, topologies, depth.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "test_util.h"

using namespace testutil;
using cgp::CompareFunc;
using cgp::CullFace;
using cgp::FrontFace;
using cgp::RasterState;
using cgp::Topology;

namespace {

RasterState tris_state() { return RasterState{}; }

/// Every pixel of fb is lit and the fragments written equal the pixel count: each pixel exactly once.
void expect_each_pixel_once(const cgp::Framebuffer& fb, const cgp::FrameStats& s) {
  EXPECT_EQ(count_lit(fb), fb.width() * fb.height()) << "gaps";
  EXPECT_EQ(s.fragments_passed_depth, static_cast<uint64_t>(fb.width()) * fb.height()) << "double hits";
}

double dyadic(double v) { return std::round(v * 256.0) / 256.0; }

}  // namespace

TEST(FillRule, RectangleWithEdgesThroughPixelCentres) {
  // Left edge x = 10.5 and top edge y = 30.5 include their pixel centres; right x = 20.5 and bottom
  // y = 10.5 exclude theirs (top-left rule in y-up window coordinates).
  for (bool reversed : {false, true}) {
    cgp::Framebuffer fb(256, 256);
    std::vector<Vertex> v = {win(fb, 10.5, 10.5), win(fb, 20.5, 10.5), win(fb, 20.5, 30.5), win(fb, 10.5, 30.5)};
    if (reversed) std::swap(v[1], v[3]);  // clockwise: the rule does not depend on winding
    RasterState st;
    st.topology = Topology::Quads;
    const auto s = draw<testprog::FlatFP>(fb, st, v);
    for (int y = 0; y < 256; ++y)
      for (int x = 0; x < 256; ++x) {
        const bool expect = x >= 10 && x <= 19 && y >= 11 && y <= 30;
        ASSERT_EQ(lit(fb, x, y), expect) << x << "," << y << " reversed=" << reversed;
      }
    EXPECT_EQ(s.fragments_passed_depth, 200u);  // the diagonal is shared without double hits
  }
}

TEST(FillRule, DiagonalThroughCentresGoesToTheLeftEdge) {
  // Edge from (0.5,0.5) to (40.5,40.5) passes through every centre (i+0.5, i+0.5).
  cgp::Framebuffer upper(64, 64), lower(64, 64);
  // Upper-left triangle: the diagonal is a right edge for it (interior on -x): centres excluded.
  draw<testprog::FlatFP>(upper, tris_state(), {win(upper, 0.5, 0.5), win(upper, 40.5, 40.5), win(upper, 0.5, 40.5)});
  // Lower-right triangle: the diagonal is a left edge (interior on +x): centres included.
  draw<testprog::FlatFP>(lower, tris_state(), {win(lower, 0.5, 0.5), win(lower, 40.5, 0.5), win(lower, 40.5, 40.5)});
  for (int i = 1; i < 40; ++i) {
    EXPECT_FALSE(lit(upper, i, i)) << i;
    EXPECT_TRUE(lit(lower, i, i)) << i;
    EXPECT_TRUE(lit(upper, i - 1, i)) << i;  // just left of the diagonal
    EXPECT_FALSE(lit(lower, i - 1, i)) << i;
  }
  EXPECT_TRUE(lit(upper, 0, 40));    // vertex (0.5, 40.5): on the top and the left edge: included
  EXPECT_FALSE(lit(upper, 40, 40));  // vertex (40.5, 40.5): on the diagonal (a right edge): excluded
  EXPECT_FALSE(lit(lower, 39, 0));   // bottom edge y = 0.5 excludes row 0
  EXPECT_FALSE(lit(lower, 40, 20));  // right edge x = 40.5 excludes column 40
  EXPECT_TRUE(lit(lower, 39, 1));
}

TEST(FillRule, FanAroundAPointHitsEveryPixelOnce) {
  const double centres[][2] = {{128.0, 128.0}, {100.5, 77.5}, {dyadic(63.37), dyadic(191.91)}, {64.0, 64.0}};
  for (const auto& c : centres)
    for (int n : {7, 64, 200}) {
      cgp::Framebuffer fb(256, 256);
      std::vector<Vertex> v = {win(fb, c[0], c[1])};
      for (int i = 0; i <= n; ++i) {
        const double a = 2.0 * M_PI * (i % n) / n;
        v.push_back(win(fb, dyadic(c[0] + 400.0 * std::cos(a)), dyadic(c[1] + 400.0 * std::sin(a))));
      }
      RasterState st;
      st.topology = Topology::TriangleFan;
      const auto s = draw<testprog::FlatFP>(fb, st, v);
      expect_each_pixel_once(fb, s);
      EXPECT_EQ(s.triangles_in, static_cast<uint64_t>(n));
    }
}

TEST(FillRule, GridsHitEveryPixelOnce) {
  std::mt19937 rng(12345);
  struct Case {
    int w, h, cells;
    double jitter;  // fraction of a cell
    bool on_tiles;
  };
  const Case cases[] = {{256, 256, 4, 0.0, true},  // lines at the 64-pixel tile borders
                        {256, 256, 16, 0.0, true}, // 16-pixel block borders
                        {256, 256, 13, 0.2, false}, {320, 200, 23, 0.2, false}, {97, 61, 9, 0.2, false}};  // <= 0.2: cells stay convex
  for (const Case& cs : cases) {
    cgp::Framebuffer fb(cs.w, cs.h);
    std::uniform_real_distribution<double> u(-cs.jitter, cs.jitter);
    const int n = cs.cells;
    std::vector<double> gx((n + 1) * (n + 1)), gy(gx.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        double x = cs.on_tiles ? i * (cs.w / double(n)) : -3.0 + i * (cs.w + 6.0) / n;
        double y = cs.on_tiles ? j * (cs.h / double(n)) : -3.0 + j * (cs.h + 6.0) / n;
        if (i > 0 && i < n) x += u(rng) * (cs.w / double(n));
        if (j > 0 && j < n) y += u(rng) * (cs.h / double(n));
        gx[j * (n + 1) + i] = dyadic(x);
        gy[j * (n + 1) + i] = dyadic(y);
      }
    std::vector<Vertex> v;
    for (size_t k = 0; k < gx.size(); ++k) v.push_back(win(fb, gx[k], gy[k]));
    std::vector<uint32_t> idx;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
        const bool diag = rng() & 1, flip = rng() & 1;
        const uint32_t t[2][3] = {{a, b, diag ? c : d}, {diag ? a : b, c, d}};
        for (const auto& tr : t) {
          idx.push_back(tr[0]);
          idx.push_back(flip ? tr[2] : tr[1]);
          idx.push_back(flip ? tr[1] : tr[2]);
        }
      }
    const auto s = draw<testprog::FlatFP>(fb, tris_state(), v, idx);
    SCOPED_TRACE(cs.w);
    expect_each_pixel_once(fb, s);
  }
}

TEST(Degenerate, ZeroAreaAndSubPixelTriangles) {
  cgp::Framebuffer fb(64, 64, {.float_color = true});
  RasterState st;
  auto s = draw<testprog::InterpFP>(fb, st, {win(fb, 10, 10), win(fb, 20, 20), win(fb, 30, 30)});
  EXPECT_EQ(s.triangles_degenerate, 1u);
  EXPECT_EQ(s.fragments_passed_depth, 0u);
  s = draw<testprog::InterpFP>(fb, st, {win(fb, 5, 5), win(fb, 5, 5), win(fb, 5, 5)});
  EXPECT_EQ(s.triangles_degenerate, 1u);
  // Snaps to one point (1/1024 px apart).
  s = draw<testprog::InterpFP>(fb, st, {win(fb, 10, 10), win(fb, 10 + 1.0 / 1024, 10), win(fb, 10, 10 + 1.0 / 1024)});
  EXPECT_EQ(s.triangles_degenerate, 1u);
  // Sub-pixel, between pixel centres: no fragment, not degenerate.
  s = draw<testprog::InterpFP>(fb, st, {win(fb, 10.1, 10.1), win(fb, 10.3, 10.1), win(fb, 10.1, 10.3)});
  EXPECT_EQ(s.triangles_degenerate, 0u);
  EXPECT_EQ(s.fragments_passed_depth, 0u);
  EXPECT_EQ(count_lit(fb), 0);
  // Sub-pixel around one centre: exactly that pixel, with a finite interpolated value.
  const F4 a(0.25f);
  s = draw<testprog::InterpFP>(fb, st, {win(fb, 10.4, 10.4, 0, 1, a), win(fb, 10.7, 10.4, 0, 1, a),
                                        win(fb, 10.4, 10.7, 0, 1, a)});
  EXPECT_EQ(s.fragments_passed_depth, 1u);
  EXPECT_EQ(count_lit(fb), 1);
  EXPECT_TRUE(lit(fb, 10, 10));
  EXPECT_EQ(fb.rgba32f()[(10 * fb.pitch() + 10) * 4], 0.25f);
  EXPECT_EQ(s.helper_lanes, 3u);
}

TEST(Degenerate, NonFinitePositionsDropTheTriangle) {
  cgp::Framebuffer fb(64, 64);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<Vertex> v = {win(fb, 1, 1), win(fb, 30, 1), win(fb, 1, 30),  // good
                           testprog::vtx(nan, 0, 0, 1), win(fb, 40, 40), win(fb, 60, 40),
                           testprog::vtx(0, 0, 0, inf), win(fb, 40, 40), win(fb, 60, 40),
                           testprog::vtx(0, -inf, 0, 1), win(fb, 40, 40), win(fb, 60, 40),
                           win(fb, 40, 40), win(fb, 60, 40), testprog::vtx(0, 0, nan, 1)};
  const auto s = draw<testprog::FlatFP>(fb, tris_state(), v);
  EXPECT_EQ(s.triangles_in, 5u);
  EXPECT_EQ(s.triangles_nonfinite, 4u);
  EXPECT_TRUE(lit(fb, 5, 5));
  EXPECT_FALSE(lit(fb, 50, 45));
}

TEST(Culling, FacesAndCounts) {
  struct Case {
    CullFace cull;
    FrontFace front;
    bool ccw_lit, cw_lit;
  };
  const Case cases[] = {{CullFace::None, FrontFace::CCW, true, true},
                        {CullFace::Back, FrontFace::CCW, true, false},
                        {CullFace::Front, FrontFace::CCW, false, true},
                        {CullFace::Back, FrontFace::CW, false, true},
                        {CullFace::Front, FrontFace::CW, true, false},
                        {CullFace::FrontAndBack, FrontFace::CCW, false, false}};
  for (const Case& c : cases) {
    cgp::Framebuffer fb(64, 64);
    RasterState st;
    st.topology = Topology::Quads;
    st.cull = c.cull;
    st.front = c.front;
    // CCW quad on the left, CW quad on the right.
    const auto s = draw<testprog::FlatFP>(fb, st, {win(fb, 2, 2), win(fb, 30, 2), win(fb, 30, 60), win(fb, 2, 60),
                                                   win(fb, 34, 2), win(fb, 34, 60), win(fb, 62, 60), win(fb, 62, 2)});
    EXPECT_EQ(lit(fb, 10, 10), c.ccw_lit);
    EXPECT_EQ(lit(fb, 50, 10), c.cw_lit);
    EXPECT_EQ(s.triangles_in, 4u);
    EXPECT_EQ(s.triangles_culled, static_cast<uint64_t>(2 * (!c.ccw_lit + !c.cw_lit)));
  }
}

TEST(Topology, StripsFansQuadsKeepWindingAndCounts) {
  cgp::Framebuffer fb(256, 64);
  RasterState st;
  st.cull = CullFace::Back;
  // Strip: zig-zag band, bottom then top, left to right: GL gives every triangle the same facing.
  std::vector<Vertex> strip;
  for (int i = 0; i < 10; ++i) strip.push_back(win(fb, 5 + 20 * i + (i & 1) * 3, (i & 1) ? 10 : 50));  // top, bottom, ...
  st.topology = Topology::TriangleStrip;
  auto s = draw<testprog::FlatFP>(fb, st, strip);
  EXPECT_EQ(s.triangles_in, 8u);
  EXPECT_EQ(s.triangles_culled, 0u);
  EXPECT_EQ(s.fragments_passed_depth, static_cast<uint64_t>(count_lit(fb)));
  st.front = FrontFace::CW;
  s = draw<testprog::FlatFP>(fb, st, strip);
  EXPECT_EQ(s.triangles_culled, 8u);
  st.front = FrontFace::CCW;

  // Quad strip: pairs (left, right) going up: quads (a,b,c,d) = (2k, 2k+1, 2k+3, 2k+2), CCW.
  cgp::Framebuffer fb2(64, 256);
  std::vector<Vertex> qs;
  for (int k = 0; k < 6; ++k) {
    qs.push_back(win(fb2, 5, 5 + 40 * k));
    qs.push_back(win(fb2, 50 + (k & 1), 5 + 40 * k));
  }
  st.topology = Topology::QuadStrip;
  s = draw<testprog::FlatFP>(fb2, st, qs);
  EXPECT_EQ(s.triangles_in, 10u);
  EXPECT_EQ(s.triangles_culled, 0u);
  EXPECT_EQ(s.fragments_passed_depth, static_cast<uint64_t>(count_lit(fb2)));
  EXPECT_TRUE(lit(fb2, 30, 100));

  // Fan and quads.
  cgp::Framebuffer fb3(64, 64);
  std::vector<Vertex> fan = {win(fb3, 32, 32)};
  for (int i = 0; i <= 8; ++i)
    fan.push_back(win(fb3, 32 + 25 * std::cos(i * M_PI / 4), 32 + 25 * std::sin(i * M_PI / 4)));
  st.topology = Topology::TriangleFan;
  s = draw<testprog::FlatFP>(fb3, st, fan);
  EXPECT_EQ(s.triangles_in, 8u);
  EXPECT_EQ(s.triangles_culled, 0u);
  EXPECT_EQ(s.fragments_passed_depth, static_cast<uint64_t>(count_lit(fb3)));
  st.topology = Topology::Quads;
  s = draw<testprog::FlatFP>(fb3, st, std::vector<Vertex>(fan.begin(), fan.begin() + 10));  // 2 quads + 2 spare
  EXPECT_EQ(s.triangles_in, 4u);
}

TEST(Topology, PrimitiveRestartAndBadIndices) {
  cgp::Framebuffer fb(64, 64);
  std::vector<Vertex> v;
  for (int i = 0; i < 8; ++i) v.push_back(win(fb, 4 + 8 * i, (i & 1) ? 10 : 40));
  RasterState st;
  st.topology = Topology::TriangleStrip;
  st.cull = CullFace::Back;
  const uint32_t R = cgp::kPrimitiveRestart;
  auto s = draw<testprog::FlatFP>(fb, st, v, {0, 1, 2, 3, R, 4, 5, 6, 7});
  EXPECT_EQ(s.triangles_in, 4u);  // 2 + 2: no triangle across the restart
  EXPECT_EQ(s.triangles_culled, 0u);
  s = draw<testprog::FlatFP>(fb, st, v, {0, 1, 2, R, R, 3, 4, R});
  EXPECT_EQ(s.triangles_in, 1u);
  st.topology = Topology::Triangles;
  s = draw<testprog::FlatFP>(fb, st, v, {0, 1, 2, 0, 1, 99});
  EXPECT_EQ(s.triangles_in, 2u);
  EXPECT_EQ(s.triangles_bad_index, 1u);
}

namespace {
bool compare(CompareFunc f, float a, float b) {  // GL: fragment value a vs stored b
  switch (f) {
    case CompareFunc::Never: return false;
    case CompareFunc::Less: return a < b;
    case CompareFunc::Equal: return a == b;
    case CompareFunc::LEqual: return a <= b;
    case CompareFunc::Greater: return a > b;
    case CompareFunc::NotEqual: return a != b;
    case CompareFunc::GEqual: return a >= b;
    case CompareFunc::Always: return true;
  }
  return false;
}
std::vector<Vertex> square(const cgp::Framebuffer& fb, float z) {
  return {win(fb, 4, 4, z), win(fb, 60, 4, z), win(fb, 60, 60, z), win(fb, 4, 60, z)};
}
/// A framebuffer with a depth buffer, cleared to transparent black and depth 1.
cgp::Framebuffer cleared_with_depth(int w, int h) {
  cgp::Framebuffer fb(w, h, {.depth = true});
  fb.clear({0, 0, 0, 0}, 1.0f);
  return fb;
}
/// The depth cases of the Order tests: 0 no depth test, 1 and 2 Less.
RasterState order_case(int depth_case) {
  RasterState st;
  st.depth_test = depth_case > 0;
  st.depth_func = CompareFunc::Less;
  return st;
}
}  // namespace

TEST(Order, LaterTrianglesWinInsideOneBatch) {
  // Eight layers of one draw over the same 2x2 pixels (4..5, 4..5), each layer two triangles of
  // one quad (a 16-lane batch holds four such quads: quads of several triangles on the same
  // pixels), no depth test, layer k's colour (k + 1)/8 in TEXCOORD0: every pixel ends with the last
  // layer's colour, in both lane modes. With a depth test, later and nearer (z falling) still
  // wins, and later but farther (z rising) loses to the first layer.
  for (cgp::LaneMode lanes : {cgp::LaneMode::Simd, cgp::LaneMode::Scalar})
    for (int depth_case = 0; depth_case < 3; ++depth_case) {
      cgp::Framebuffer fb = cleared_with_depth(16, 16);
      const RasterState st = order_case(depth_case);
      std::vector<testprog::Vertex> v;
      for (int k = 0; k < 8; ++k) {
        const float c = static_cast<float>(k + 1) / 8.0f;
        const float dz = 0.1f * static_cast<float>(k);
        const float z = depth_case == 2 ? -0.5f + dz : 0.5f - dz;
        const F4 col{c, c, c, 1.0f};
        for (const auto& [x, y] : {std::pair{4.0, 4.0}, {6.0, 4.0}, {6.0, 6.0}, {4.0, 4.0}, {6.0, 6.0}, {4.0, 6.0}})
          v.push_back(win(fb, x, y, z, 1.0f, col));
      }
      const cgp::FrameStats s = draw<testprog::InterpFP>(fb, st, v, {}, {}, lanes);
      SCOPED_TRACE(::testing::Message() << "depth case " << depth_case
                                        << (lanes == cgp::LaneMode::Simd ? " simd" : " scalar"));
      EXPECT_EQ(s.quads, depth_case == 2 ? 2u : 16u);  // farther layers fail the test before shading
      EXPECT_EQ(s.fragments_passed_depth, depth_case == 2 ? 4u : 32u);
      const int want = depth_case == 2 ? 32 : 255;  // the first layer (1/8) or the last (8/8)
      for (int y = 4; y <= 5; ++y)
        for (int x = 4; x <= 5; ++x) EXPECT_EQ(px(fb, x, y)[0], want) << "pixel " << x << "," << y;
      EXPECT_EQ(count_lit(fb), 4);
    }
}

TEST(Order, AWholeBlockDrawnAfterQuadsWaitingInABatchLandsAfterThem) {
  // One draw: layer A covers the quad at pixels 4..5 x 4..5 (two triangles) and pixel 12, 12
  // (one): with 16 lanes these three partly covered quads wait in the packed batch. Then one
  // triangle of layer B covers the whole 4x4 block 4..7 x 4..7 (four live quads: shaded at once).
  // B is later, so it wins on 4..5 x 4..5 (the waiting quads of its block are written first), and
  // A's pixel 12, 12 is still written. With a depth test and B farther, A keeps 4..5 x 4..5.
  for (cgp::LaneMode lanes : {cgp::LaneMode::Simd, cgp::LaneMode::Scalar})
    for (int depth_case = 0; depth_case < 3; ++depth_case) {
      cgp::Framebuffer fb = cleared_with_depth(16, 16);
      const RasterState st = order_case(depth_case);
      std::vector<testprog::Vertex> v;
      const auto quad = [&](double x0, double y0, float z, float c) {
        const F4 col{c, c, c, 1.0f};
        for (const auto& [x, y] :
             {std::pair{x0, y0}, {x0 + 2, y0}, {x0 + 2, y0 + 2}, {x0, y0}, {x0 + 2, y0 + 2}, {x0, y0 + 2}})
          v.push_back(win(fb, x, y, z, 1.0f, col));
      };
      quad(4, 4, 0.0f, 0.25f);  // A
      for (const auto& [x, y] : {std::pair{12.0, 12.0}, {13.5, 12.0}, {12.0, 13.5}})
        v.push_back(win(fb, x, y, 0.0f, 1.0f, F4{0.25f, 0.25f, 0.25f, 1.0f}));
      const float zb = depth_case == 2 ? 0.5f : -0.5f;  // B: pixel centres x + y < 16 from (4, 4)
      for (const auto& [x, y] : {std::pair{4.0, 4.0}, {12.0, 4.0}, {4.0, 12.0}})
        v.push_back(win(fb, x, y, zb, 1.0f, F4{1.0f, 1.0f, 1.0f, 1.0f}));
      draw<testprog::InterpFP>(fb, st, v, {}, {}, lanes);
      SCOPED_TRACE(::testing::Message() << "depth case " << depth_case
                                        << (lanes == cgp::LaneMode::Simd ? " simd" : " scalar"));
      const int a = 64, b = 255;  // 0.25 and 1.0 as UNORM8
      for (int y = 4; y <= 7; ++y)
        for (int x = 4; x <= 7; ++x) {
          const bool in_a = x <= 5 && y <= 5;
          EXPECT_EQ(px(fb, x, y)[0], in_a && depth_case == 2 ? a : b) << "pixel " << x << "," << y;
        }
      EXPECT_EQ(px(fb, 12, 12)[0], a);
      EXPECT_EQ(px(fb, 13, 12)[0], 0);
      EXPECT_EQ(px(fb, 3, 3)[0], 0);
    }
}

TEST(Depth, NearerWinsInEitherOrder) {
  for (bool near_first : {true, false}) {
    cgp::Framebuffer fb(64, 64, {.depth = true});
    fb.clear({0, 0, 0, 0}, 1.0f);
    RasterState st;
    st.topology = Topology::Quads;
    st.depth_test = true;
    const testprog::FlatFP::Uniforms red{{1, 0, 0, 1}}, green{{0, 1, 0, 1}};
    if (near_first) draw<testprog::FlatFP>(fb, st, square(fb, -0.5f), {}, red);
    draw<testprog::FlatFP>(fb, st, square(fb, 0.5f), {}, green);
    if (!near_first) draw<testprog::FlatFP>(fb, st, square(fb, -0.5f), {}, red);
    EXPECT_EQ(px(fb, 30, 30)[0], 255);
    EXPECT_EQ(px(fb, 30, 30)[1], 0);
    EXPECT_EQ(fb.depth()[30 * fb.pitch() + 30], 0.25f);  // window z = 0.5 * z_ndc + 0.5
    EXPECT_EQ(fb.depth()[1 * fb.pitch() + 1], 1.0f);
  }
}

TEST(Depth, EveryCompareFuncAndWriteMask) {
  const CompareFunc funcs[] = {CompareFunc::Never,   CompareFunc::Less,     CompareFunc::Equal,  CompareFunc::LEqual,
                               CompareFunc::Greater, CompareFunc::NotEqual, CompareFunc::GEqual, CompareFunc::Always};
  for (CompareFunc f : funcs)
    for (float zb : {-0.5f, 0.0f, 0.5f})
      for (bool write : {true, false}) {
        cgp::Framebuffer fb(64, 64, {.depth = true});
        fb.clear({0, 0, 0, 0}, 1.0f);
        RasterState st;
        st.topology = Topology::Quads;
        st.depth_test = true;
        st.depth_func = CompareFunc::Always;
        draw<testprog::FlatFP>(fb, st, square(fb, 0.0f), {}, {{1, 0, 0, 1}});
        st.depth_func = f;
        st.depth_write = write;
        const auto s = draw<testprog::FlatFP>(fb, st, square(fb, zb), {}, {{0, 1, 0, 1}});
        const float zw = 0.5f * zb + 0.5f;
        const bool pass = compare(f, zw, 0.5f);
        EXPECT_EQ(px(fb, 30, 30)[1] == 255, pass) << int(f) << " " << zb;
        EXPECT_EQ(fb.depth()[30 * fb.pitch() + 30], pass && write ? zw : 0.5f) << int(f) << " " << zb;
        EXPECT_EQ(s.fragments_passed_depth, pass ? 56u * 56u : 0u);
      }
}

TEST(Depth, BlocksCrossingTheRightEdgeTouchOnlyCoveredPixels) {
  // Width and height not multiples of 4: the 4x4 blocks at the right edge reach past the row end
  // (into the next row, or past the buffer on the last row). Only covered pixels may be read or
  // written: the uncovered left columns keep the cleared depth, the covered right ones get z.
  for (int W : {61, 62, 63, 65, 67}) {
    const int H = 37;
    cgp::Framebuffer fb(W, H, {.depth = true});
    fb.clear({0, 0, 0, 0}, 1.0f);
    RasterState st;
    st.topology = Topology::Quads;
    st.depth_test = true;
    const double x0 = W / 2 + 0.25;
    const auto s = draw<testprog::FlatFP>(fb, st, {win(fb, x0, 0, 0.0f), win(fb, W, 0, 0.0f), win(fb, W, H, 0.0f),
                                                   win(fb, x0, H, 0.0f)},
                                          {}, {{1, 1, 1, 1}});
    int covered = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const bool in = x + 0.5 > x0;
        covered += in;
        EXPECT_EQ(fb.depth()[y * fb.pitch() + x], in ? 0.5f : 1.0f) << W << ": " << x << "," << y;
        EXPECT_EQ(lit(fb, x, y), in) << W << ": " << x << "," << y;
      }
    EXPECT_EQ(s.fragments_passed_depth, static_cast<uint64_t>(covered));
  }
}

TEST(Depth, InterpolatedLinearlyInWindowSpaceAndIgnoredWithoutBuffer) {
  cgp::Framebuffer fb(64, 64, {.depth = true});
  fb.clear({0, 0, 0, 0}, 1.0f);
  RasterState st;
  st.depth_test = true;
  st.depth_func = CompareFunc::Always;
  // z_ndc varies with x only; different w must not make window z perspective-interpolated.
  draw<testprog::FlatFP>(fb, st, {win(fb, 0, 0, -1.0f, 1.0f), win(fb, 64, 0, 1.0f, 2.0f), win(fb, 0, 64, -1.0f, 4.0f)});
  for (int x : {3, 20, 40}) {
    const int y = 5;
    // Screen-space barycentrics of the pixel centre: window z = 0 + (x+0.5)/64 * 1.
    EXPECT_NEAR(fb.depth()[y * fb.pitch() + x], (x + 0.5) / 64.0, 1e-6) << x;
  }
  cgp::Framebuffer nodepth(64, 64);
  st.depth_func = CompareFunc::Never;  // no depth buffer: the test is off (GL)
  draw<testprog::FlatFP>(nodepth, st, square(nodepth, 0.0f));
  EXPECT_TRUE(lit(nodepth, 30, 30));
}

namespace {
/// Random triangles over a 100x75 framebuffer (16x16 blocks crossing its right and top edges), of
/// every size, at random depths, some drawn twice at the very same depth and some again a few
/// ulps nearer or farther, each with its own colour.
std::vector<Vertex> depth_bounds_scene(const cgp::Framebuffer& fb, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> px(-20.0, 120.0), size(1.0, 70.0), unit(0.0, 1.0);
  std::uniform_real_distribution<float> depth(-0.9f, 0.9f), w(0.5f, 2.0f);
  std::vector<Vertex> v;
  for (int k = 0; k < 120; ++k) {
    const double cx = px(rng), cy = px(rng) * 0.75, r = size(rng);
    const F4 col{static_cast<float>(unit(rng)), static_cast<float>(unit(rng)), static_cast<float>(k) / 128.0f, 1.0f};
    Vertex t[3];
    for (auto& p : t) {
      const double a = unit(rng) * 6.2831853;
      p = win(fb, cx + r * std::cos(a), cy + r * std::sin(a), depth(rng), w(rng), col);
    }
    v.insert(v.end(), t, t + 3);
    const double again = unit(rng);
    if (again < 0.3) {  // the same triangle again: equal depths (Less fails, LEqual passes)
      for (Vertex p : t) {
        p.a0 = F4{col.y, col.x, 1.0f, 1.0f};
        v.push_back(p);
      }
    } else if (again < 0.5) {  // a hair nearer or farther at each vertex
      const float step = unit(rng) < 0.5 ? -1.0f : 1.0f;
      for (Vertex p : t) {
        p.position.z = std::nextafter(p.position.z, p.position.z + step);
        p.a0 = F4{1.0f, col.y, col.x, 1.0f};
        v.push_back(p);
      }
    }
  }
  return v;
}
}  // namespace

TEST(DepthBounds, SkipBlocksOnlyWhereEveryPixelFails) {
  // The same draws with and without the depth bounds per 16x16 block: bit-identical colour and
  // depth, for every compare function, with depth writes on and off, both lane modes, on a
  // freshly cleared framebuffer (the bounds start from the clear) and drawn over again (they
  // start from the depth plane). Less and LEqual with depth writes must skip blocks; nothing else
  // may.
  uint64_t hidden_less = 0;
  for (CompareFunc func : {CompareFunc::Less, CompareFunc::LEqual, CompareFunc::Greater, CompareFunc::Always})
    for (bool write : {true, false})
      for (cgp::LaneMode lanes : {cgp::LaneMode::Simd, cgp::LaneMode::Scalar}) {
        RasterState st;
        st.depth_test = true;
        st.depth_func = func;
        st.depth_write = write;
        cgp::Framebuffer on(100, 75, {.depth = true}), off(100, 75, {.depth = true});
        const float clear_depth = func == CompareFunc::Greater ? 0.0f : 1.0f;
        on.clear({0, 0, 0, 0}, clear_depth);
        off.clear({0, 0, 0, 0}, clear_depth);
        cgp::FrameStats s_on, s_off;
        for (unsigned seed : {1u, 2u}) {
          const std::vector<Vertex> v = depth_bounds_scene(on, seed);
          for (bool bounds : {true, false}) {
            cgp::DrawOptions o;
            o.lanes = lanes;
            o.stats = bounds ? &s_on : &s_off;
            o.depth_bounds = bounds;
            cgp::Pipeline<testprog::PassVP, testprog::InterpFP>::draw(bounds ? on : off, st, v, {}, {}, {}, o);
          }
        }
        SCOPED_TRACE(::testing::Message() << "func " << static_cast<int>(func) << " write " << write
                                          << (lanes == cgp::LaneMode::Simd ? " simd" : " scalar"));
        EXPECT_EQ(on.rgba8_image(), off.rgba8_image());
        EXPECT_EQ(on.depth_image(), off.depth_image());
        EXPECT_EQ(s_on.fragments_passed_depth, s_off.fragments_passed_depth);
        EXPECT_EQ(s_off.blocks16_hidden, 0u);
        EXPECT_EQ(s_on.blocks16_hidden + s_on.blocks16_partial + s_on.blocks16_full,
                  s_off.blocks16_partial + s_off.blocks16_full);
        if ((func == CompareFunc::Less || func == CompareFunc::LEqual) && write) {
          EXPECT_GT(s_on.blocks16_hidden, 0u);
          hidden_less += s_on.blocks16_hidden;
        } else {  // other tests, or nothing written: the stored depths are the clear's
          EXPECT_EQ(s_on.blocks16_hidden, 0u);
        }
      }
  EXPECT_GT(hidden_less, 0u);
}

TEST(DepthBounds, ASlopedTriangleIsSkippedBlockByBlockWhereItsRangeStraddlesTheStoredDepth) {
  // A square at z = 0 over the left half, then a quad over everything whose depth falls from
  // z = 0.9 (left edge) to -0.9 (right edge): behind the square over the whole left half, in front
  // of the clear over the right half. Each of its triangles spans depths on both sides of the
  // square's, so its depth range decides nothing and the blocks over the square can only be
  // skipped by the bound over each block: all 16 of them (some visited by both triangles).
  for (CompareFunc func : {CompareFunc::Less, CompareFunc::LEqual}) {
    RasterState st;
    st.topology = Topology::Quads;
    st.depth_test = true;
    st.depth_func = func;
    cgp::Framebuffer on = cleared_with_depth(128, 64), off = cleared_with_depth(128, 64);
    cgp::FrameStats s_on, s_off;
    for (bool bounds : {true, false}) {
      cgp::Framebuffer& fb = bounds ? on : off;
      const std::vector<Vertex> sq{win(fb, 0, 0, 0.0f), win(fb, 64, 0, 0.0f), win(fb, 64, 64, 0.0f),
                                   win(fb, 0, 64, 0.0f)};
      const std::vector<Vertex> slope{win(fb, 0, 0, 0.9f), win(fb, 128, 0, -0.9f), win(fb, 128, 64, -0.9f),
                                      win(fb, 0, 64, 0.9f)};
      cgp::DrawOptions o;
      o.depth_bounds = bounds;
      cgp::Pipeline<testprog::PassVP, testprog::FlatFP>::draw(fb, st, sq, {}, {}, {{1, 0, 0, 1}}, o);
      o.stats = bounds ? &s_on : &s_off;
      cgp::Pipeline<testprog::PassVP, testprog::FlatFP>::draw(fb, st, slope, {}, {}, {{0, 0, 1, 1}}, o);
    }
    SCOPED_TRACE(func == CompareFunc::Less ? "Less" : "LEqual");
    EXPECT_EQ(on.rgba8_image(), off.rgba8_image());
    EXPECT_EQ(on.depth_image(), off.depth_image());
    EXPECT_EQ(s_on.fragments_passed_depth, 64u * 64u);
    EXPECT_EQ(s_off.fragments_passed_depth, 64u * 64u);
    EXPECT_GE(s_on.blocks16_hidden, 16u);
    EXPECT_EQ(s_on.blocks16_hidden + s_on.blocks16_partial + s_on.blocks16_full,
              s_off.blocks16_partial + s_off.blocks16_full);
    EXPECT_EQ(px(on, 20, 20)[0], 255);  // the square's red where the slope is behind it
    EXPECT_EQ(px(on, 100, 20)[2], 255);
  }
}

TEST(DepthBounds, AnEqualDepthIsNeverSkippedAndBlocksReachingPastTheStoredOnesAreDrawn) {
  // A 64x64 square (two triangles) at one depth, then the same square again in another colour:
  // the bound of a triangle's depth lies below its depths by a margin wider than rounding, so an
  // equal depth is never skipped (Less then keeps the first colour, LEqual takes the second).
  // Then a square farther than the first over its right half and beyond: the 8 blocks over the
  // first square are skipped (10 visits: two blocks on the diagonal are visited by both
  // triangles), the ones reaching past it (the clear's depth there) are drawn.
  for (CompareFunc func : {CompareFunc::Less, CompareFunc::LEqual}) {
    cgp::Framebuffer fb = cleared_with_depth(128, 64);
    RasterState st;
    st.topology = Topology::Quads;
    st.depth_test = true;
    st.depth_func = func;
    const auto sq = [&](double x0, double x1, float z) {
      return std::vector<Vertex>{win(fb, x0, 0, z), win(fb, x1, 0, z), win(fb, x1, 64, z), win(fb, x0, 64, z)};
    };
    const testprog::FlatFP::Uniforms red{{1, 0, 0, 1}}, green{{0, 1, 0, 1}}, blue{{0, 0, 1, 1}};
    draw<testprog::FlatFP>(fb, st, sq(0, 64, 0.0f), {}, red);
    const cgp::FrameStats again = draw<testprog::FlatFP>(fb, st, sq(0, 64, 0.0f), {}, green);
    EXPECT_EQ(again.blocks16_hidden, 0u);
    EXPECT_EQ(px(fb, 10, 10)[1], func == CompareFunc::Less ? 0 : 255);
    const cgp::FrameStats far = draw<testprog::FlatFP>(fb, st, sq(32, 96, 0.5f), {}, blue);
    EXPECT_EQ(far.blocks16_hidden, 10u);
    EXPECT_EQ(far.fragments_passed_depth, 32u * 64u);
    EXPECT_EQ(px(fb, 40, 10)[2], 0);
    EXPECT_EQ(px(fb, 64, 0)[2], 255);
    EXPECT_EQ(px(fb, 95, 63)[2], 255);
  }
}

TEST(NarrowEdges, SameImageAndCountsAsSixtyFourBitEdges) {
  // Triangles from a fraction of a pixel to far past the framebuffer (whose edge values reach
  // 2^40 and more, so that the 32-bit arithmetic applies to some 4x4 blocks of a triangle and not
  // to others), a third of them with edges through pixel centres (the ties), drawn with the
  // 32-bit edges where they fit and with 64-bit edges everywhere: bit-identical colour and
  // depth, the same counters, with the depth test and without.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> px(-50.0, 370.0), unit(0.0, 1.0), logr(-1.0, 11.0);
  std::uniform_real_distribution<float> depth(-0.9f, 0.9f), w(0.5f, 2.0f);
  for (bool depth_test : {true, false})
    for (cgp::LaneMode lanes : {cgp::LaneMode::Simd, cgp::LaneMode::Scalar}) {
      cgp::Framebuffer on(320, 240, {.depth = true}), off(320, 240, {.depth = true});
      on.clear({0, 0, 0, 0}, 1.0f);
      off.clear({0, 0, 0, 0}, 1.0f);
      std::vector<Vertex> v;
      for (int k = 0; k < 400; ++k) {
        const double cx = px(rng), cy = px(rng) * 0.75, r = std::exp2(logr(rng));
        const F4 col{static_cast<float>(unit(rng)), static_cast<float>(unit(rng)), static_cast<float>(k) / 512.0f,
                     1.0f};
        const bool snap = k % 3 == 0;  // vertices on a half-pixel grid: edges through pixel centres
        for (int i = 0; i < 3; ++i) {
          const double a = unit(rng) * 6.2831853;
          double x = cx + r * std::cos(a), y = cy + r * std::sin(a);
          if (snap) x = std::round(2.0 * x) / 2.0, y = std::round(2.0 * y) / 2.0;
          v.push_back(win(on, x, y, depth(rng), w(rng), col));
        }
      }
      RasterState st;
      st.depth_test = depth_test;
      cgp::FrameStats s_on, s_off;
      for (bool narrow : {true, false}) {
        cgp::DrawOptions o;
        o.lanes = lanes;
        o.stats = narrow ? &s_on : &s_off;
        o.narrow_edges = narrow;
        cgp::Pipeline<testprog::PassVP, testprog::InterpFP>::draw(narrow ? on : off, st, v, {}, {}, {}, o);
      }
      SCOPED_TRACE(::testing::Message() << "depth " << depth_test
                                        << (lanes == cgp::LaneMode::Simd ? " simd" : " scalar"));
      EXPECT_EQ(on.rgba8_image(), off.rgba8_image());
      EXPECT_EQ(on.depth_image(), off.depth_image());
      EXPECT_EQ(s_on.fragments_shaded, s_off.fragments_shaded);
      EXPECT_EQ(s_on.fragments_passed_depth, s_off.fragments_passed_depth);
      EXPECT_EQ(s_on.blocks4_empty, s_off.blocks4_empty);
      EXPECT_EQ(s_on.blocks4_partial, s_off.blocks4_partial);
      EXPECT_EQ(s_on.blocks4_full, s_off.blocks4_full);
      EXPECT_GT(s_on.fragments_passed_depth, 0u);
    }
}
