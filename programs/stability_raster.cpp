// Stability catalogue, group "raster": real draws through cgp::Pipeline (clipping, setup, binning,
// perspective-correct interpolation, depth) on extreme clip-space triangles. See programs/stability.h.
//
// The test programs: the vertex program passes the clip position through and also hands it on as
// a varying `a` (TEXCOORD0), plus a second varying `b` (TEXCOORD1); the fragment program writes
// (b.x, b.y, b.z, 1) to the float colour buffer. Because `a` is the clip position itself,
// perspective-correct interpolation must give, at each covered pixel, a point whose a.xy / a.w is
// that pixel's centre in NDC and whose a.z / a.w is its NDC depth: an exact check of clipping,
// setup and interpolation that needs no reference rasterizer. Every case also scans the whole
// float colour and depth buffers for non-finite values and checks the draw's counters.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "pipeline/cg_types.h"
#include "pipeline/pipeline.h"
#include "programs/stability_internal.h"

namespace cgprog::stability {
namespace {

using cg::Semantic;

struct StabVP {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float4_t<L> position, b;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::position, Semantic::POSITION, "position"),
                        cg::bind(&Input::b, Semantic::TEXCOORD1, "b")};
    }
  };
  template <class L>
  struct Output {
    cg::float4_t<L> position, a, b;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Output::position, Semantic::POSITION, "oPosition"),
                        cg::bind(&Output::a, Semantic::TEXCOORD0, "oA"),
                        cg::bind(&Output::b, Semantic::TEXCOORD1, "oB")};
    }
  };
  template <class L>
  static Output<L> main(const Input<L>& in, const Uniforms&) {
    return {in.position, in.position, in.b};
  }
};

struct StabFP {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float4_t<L> a, b;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::a, Semantic::TEXCOORD0, "a"), cg::bind(&Input::b, Semantic::TEXCOORD1, "b")};
    }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms&, Ctx&) {
    return cg::float4_t<L>(in.b.x, in.b.y, in.b.z, L(1.0f));
  }
};

using Pipe = cgp::Pipeline<StabVP, StabFP>;
using Vertex = StabVP::Input<float>;
constexpr int kSize = 64;  // framebuffer width = height (viewport = framebuffer)
constexpr double kHalf = kSize / 2.0;
constexpr double kDepthBound = 1e-6;  // window depth against a.z / a.w: a few float ulps at 1

struct Tri {
  std::array<std::array<float, 4>, 3> p;
  std::array<std::array<float, 4>, 3> b{};  ///< the second varying per vertex
};

/// What a draw is expected to do, besides "no non-finite pixel".
struct RasterExpect {
  enum class Counter { Drawn, Clipped, Outside, Degenerate, Nonfinite } counter = Counter::Drawn;
  int covered = -1;            ///< exact number of covered pixels (-1: any)
  int max_covered = -1;        ///< at most (-1: any)
  bool check_geometry = true;  ///< a.xy/a.w at the pixel centre, a.z/a.w at the depth
  bool check_b = false;        ///< b against its double interpolation, relative to max |b|
};

const char* counter_name(RasterExpect::Counter c) {
  switch (c) {
    case RasterExpect::Counter::Drawn: return "drawn (not clipped)";
    case RasterExpect::Counter::Clipped: return "clipped";
    case RasterExpect::Counter::Outside: return "dropped as outside";
    case RasterExpect::Counter::Degenerate: return "dropped as degenerate";
    case RasterExpect::Counter::Nonfinite: return "dropped as non-finite (counted)";
  }
  return "";
}

/// The window position a vertex snaps to (8 sub-pixel bits, round to nearest), for the oracle.
double snapped(double ndc) { return std::floor((kHalf + kHalf * ndc) * 256.0 + 0.5) / 256.0; }

/// The screen-space barycentrics of (px, py) in the snapped triangle of unclipped, w > 0 vertices.
bool screen_bary(const Tri& t, double px, double py, double (&l)[3]) {
  double X[3], Y[3];
  for (int i = 0; i < 3; ++i) {
    X[i] = snapped(double(t.p[i][0]) / t.p[i][3]);
    Y[i] = snapped(double(t.p[i][1]) / t.p[i][3]);
  }
  const double area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
  if (area == 0) return false;
  l[0] = ((X[1] - px) * (Y[2] - py) - (X[2] - px) * (Y[1] - py)) / area;
  l[1] = ((X[2] - px) * (Y[0] - py) - (X[0] - px) * (Y[2] - py)) / area;
  l[2] = 1 - l[0] - l[1];
  return true;
}

Measurement measure_draw(const Tri& t, const RasterExpect& ex) {
  cgp::Framebuffer fb(kSize, kSize, {.depth = true, .float_color = true});
  fb.clear({0, 0, 0, 0}, 1.0f);
  cgp::RasterState rs;
  rs.depth_test = true;
  rs.depth_func = cgp::CompareFunc::Always;  // every fragment writes its depth: the buffer shows them all
  std::vector<Vertex> vs(3);
  for (size_t i = 0; i < 3; ++i) {
    vs[i].position = {t.p[i][0], t.p[i][1], t.p[i][2], t.p[i][3]};
    vs[i].b = {t.b[i][0], t.b[i][1], t.b[i][2], t.b[i][3]};
  }
  cgp::FrameStats st;
  cgp::DumpBuffers dumps;
  dumps.requested = {"a"};
  cgp::DrawOptions opt;
  opt.stats = &st;
  opt.dumps = &dumps;
  Pipe::draw(fb, rs, vs, {}, {}, {}, opt);

  Measurement m;
  m.finite = true;
  const std::vector<float> coli = fb.rgba32f_image(), depi = fb.depth_image();
  const float* col = coli.data();
  const float* dep = depi.data();
  const size_t npx = static_cast<size_t>(kSize) * kSize;
  for (size_t i = 0; i < npx * 4; ++i)
    if (!std::isfinite(col[i])) m.finite = false;
  for (size_t i = 0; i < npx; ++i)
    if (!std::isfinite(dep[i])) m.finite = false;
  const std::vector<float>* a = nullptr;
  for (const auto& buf : dumps.buffers)
    if (buf.name == "a" && buf.components == 4) a = &buf.data;

  // Geometry: a.xy / a.w against the pixel centre (in pixels), a.z / a.w against the stored depth.
  int covered = 0;
  double geo = 0, depth_err = 0, b_err = 0, bmax = 0;
  for (const auto& bv : t.b)
    for (float c : bv) bmax = std::max(bmax, std::min(std::fabs(double(c)), 0x1p126));
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const size_t i = static_cast<size_t>(y) * kSize + x;
      if (col[i * 4 + 3] != 1.0f) continue;
      ++covered;
      if (ex.check_geometry && a) {
        const double aw = (*a)[i * 4 + 3];
        const double ex_ = kHalf + kHalf * ((*a)[i * 4 + 0] / aw), ey_ = kHalf + kHalf * ((*a)[i * 4 + 1] / aw);
        const double e = std::max(std::fabs(ex_ - (x + 0.5)), std::fabs(ey_ - (y + 0.5)));
        geo = std::isnan(e) ? e : std::max(geo, e);
        const double dz = std::fabs((0.5 * ((*a)[i * 4 + 2] / aw) + 0.5) - dep[i]);
        depth_err = std::isnan(dz) ? dz : std::max(depth_err, dz);
      }
      if (ex.check_b) {
        double l[3];
        if (screen_bary(t, x + 0.5, y + 0.5, l)) {
          for (int c = 0; c < 3; ++c) {
            // Perspective-correct: (Σ l_i b_i / w_i) / (Σ l_i / w_i).
            double num_ = 0, den = 0;
            for (int k = 0; k < 3; ++k) {
              // Varyings are documented to be clamped to ±2^126 (pipeline/setup.h).
              const double bk = std::clamp<double>(t.b[static_cast<size_t>(k)][static_cast<size_t>(c)], -0x1p126, 0x1p126);
              num_ += l[k] * bk / t.p[static_cast<size_t>(k)][3];
              den += l[k] / t.p[static_cast<size_t>(k)][3];
            }
            const double e = std::fabs(col[i * 4 + static_cast<size_t>(c)] - num_ / den) / bmax;
            b_err = std::isnan(e) ? e : std::max(b_err, e);
          }
        }
      }
    }
  using C = RasterExpect::Counter;
  bool counter_ok = false;
  switch (ex.counter) {
    case C::Drawn: counter_ok = st.triangles_clipped == 0 && st.triangles_degenerate == 0; break;
    case C::Clipped: counter_ok = st.triangles_clipped == 1; break;
    case C::Outside: counter_ok = st.triangles_outside == 1; break;
    case C::Degenerate: counter_ok = st.triangles_degenerate == 1; break;
    case C::Nonfinite: counter_ok = st.triangles_nonfinite == 1; break;
  }
  const bool cover_ok = (ex.covered < 0 || covered == ex.covered) && (ex.max_covered < 0 || covered <= ex.max_covered);
  // a.z / a.w and the stored depth come from the same barycentrics (no snapping between them), so
  // only float rounding separates them.
  const bool depth_ok = !ex.check_geometry || depth_err <= kDepthBound;
  m.holds = counter_ok && cover_ok && depth_ok;
  m.error = 0;
  if (ex.check_geometry) m.error = geo;
  if (ex.check_b) m.error = b_err;
  if (std::isnan(geo) || std::isnan(depth_err) || std::isnan(b_err)) m.error = NAN;
  m.result = std::to_string(covered) + " px; clipped " + std::to_string(st.triangles_clipped) + ", outside " +
             std::to_string(st.triangles_outside) + ", degenerate " + std::to_string(st.triangles_degenerate) +
             ", non-finite " + std::to_string(st.triangles_nonfinite);
  m.note = "position error " + num(geo) + " px, depth error " + num(depth_err) +
           (ex.check_b ? ", b relative error " + num(b_err) : "") + (counter_ok ? "" : "; counters differ") +
           (cover_ok ? "" : "; covered pixel count differs") + (depth_ok ? "" : "; depth error above 1e-6");
  return m;
}

std::string describe(const Tri& t) {
  // Appended piece by piece (GCC 12 warns falsely, -Wrestrict, on a chain of operator+ here).
  std::string s;
  for (size_t i = 0; i < 3; ++i) {
    s.append(i ? " (" : "(");
    for (size_t c = 0; c < 4; ++c) {
      if (c) s.push_back(',');
      s.append(num(t.p[i][c]));
    }
    s.push_back(')');
  }
  return s;
}

/// A clip-space vertex at window pixel (px, py), NDC depth zn, clip w.
std::array<float, 4> at_px(double px, double py, double zn, double w) {
  return {static_cast<float>((px / kHalf - 1) * w), static_cast<float>((py / kHalf - 1) * w), static_cast<float>(zn * w),
          static_cast<float>(w)};
}

/// gluPerspective-style clip position of eye-space (xe, ye, ze) with near n, far f (fovy 90, aspect 1).
std::array<float, 4> perspective(double xe, double ye, double ze, double n, double f) {
  const double A = -(f + n) / (f - n), B = -2 * f * n / (f - n);
  return {static_cast<float>(xe), static_cast<float>(ye), static_cast<float>(A * ze + B), static_cast<float>(-ze)};
}

}  // namespace

void add_raster_cases(Catalogue& cat) {
  using C = RasterExpect::Counter;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  // 1/64 px covers the 8-bit sub-pixel snap (<= 1/512 px per vertex) plus float interpolation.
  constexpr double kGeo = 1.0 / 64;
  auto add = [&](std::string label, Tri t, RasterExpect ex, std::string extra = "") {
    CaseDef d = new_case("raster", label, "pipeline-draw", describe(t) + (extra.empty() ? "" : "; " + extra),
                          "cgp::Pipeline::draw (64x64, simd lanes)");
    std::string text = std::string("no non-finite pixel; ") + counter_name(ex.counter);
    if (ex.covered >= 0) text += "; " + std::to_string(ex.covered) + " px covered";
    if (ex.max_covered >= 0) text += "; at most " + std::to_string(ex.max_covered) + " px covered";
    if (ex.check_b)
      d.c.expect = accurate(1e-5, "rel", text + "; varyings clamped to ±2^126 (documented), then within 1e-5 of "
                                                "max|b| of their double perspective-correct interpolation");
    else if (ex.check_geometry)
      d.c.expect = accurate(kGeo, "px", text + "; interpolated position within 1/64 px of the pixel centre, depth "
                                              "within 1e-6 of its a.z/a.w");
    else
      d.c.expect = robust(text);
    d.measure = [t, ex] { return measure_draw(t, ex); };
    cat.push_back(std::move(d));
  };
  const double zn = 0.25;
  add("baseline", {{at_px(8, 8, zn, 1), at_px(56, 12, zn, 1), at_px(20, 60, zn, 1)}}, {C::Drawn});
  add("vertex-1e6-px-off-screen", {{at_px(-4, 10, zn, 1), at_px(1e6, 30, zn, 1), at_px(-4, 50, zn, 1)}}, {C::Clipped},
      "one vertex 1e6 px to the right (guard band clipping)");
  add("vertices-1e6-px-all-sides", {{at_px(-1e6, -1e6, zn, 1), at_px(1e6, -1e6, zn, 1), at_px(32, 1e6, zn, 1)}},
      {C::Clipped, kSize * kSize}, "every pixel covered");
  add("covers-viewport-1000x", {{at_px(-1400, -1400, zn, 1), at_px(1500, -1400, zn, 1), at_px(32, 1500, zn, 1)}},
      {C::Drawn, kSize * kSize}, "area ~1000x the viewport, inside the guard band");
  add("w-1e-30", {{at_px(32, 32, 0, 1e-30), at_px(60, 4, zn, 1), at_px(60, 60, zn, 1)}}, {C::Drawn},
      "w -> 0+: one vertex w = 1e-30 (at the centre)");
  // Beyond a w ratio of 2^100 the pipeline caps the perspective weights (pipeline/setup.h): the
  // varyings stay accurate relative to their range, but a projective ratio such as a.x / a.w of the
  // near vertex (both ~w) is no longer resolved, so these cases check b instead of the geometry.
  {
    RasterExpect ex{C::Drawn};
    ex.check_geometry = false;
    ex.check_b = true;
    Tri t{{at_px(32, 32, 0, 1e-40), at_px(60, 4, zn, 1), at_px(60, 60, zn, 1)}};
    t.b = {{{1, -2, 0.5f, 0}, {-3, 4, 0.25f, 0}, {5, 6, -1, 0}}};
    add("w-1e-40-denormal", t, ex, "w -> 0+: one vertex w = 1e-40 (denormal)");
    t.p[0] = {0, 0, 0, 1e-45f};
    add("w-min-denormal", t, ex, "w = 1e-45 (the smallest float)");
    // The far edge through a column of pixel centres (a covered left edge, so b0 = 0 there): with
    // the weights 1e-45 / 1e30 flushed to 0 this column would divide 0 by 0.
    Tri f{{at_px(32, 32, 0, 1e-45), at_px(4.5, 60, zn, 1e30), at_px(4.5, 4, zn, 1e30)}};
    f.b = t.b;
    add("w-ratio-1e75-far-edge", f, ex, "w = 1e-45 and 1e30; the far edge on pixel centres x = 4.5");
  }
  {
    Tri t{{at_px(32, 32, 0, 1), at_px(60, 4, zn, 1), at_px(60, 60, zn, 1)}};
    t.p = {{{0.1f, 0.1f, 0, -1}, {0.5f, 0.1f, 0, -1}, {0.1f, 0.5f, 0, -1}}};
    add("w-negative-all", t, {C::Outside, 0, -1, false}, "every w = -1");
  }
  {
    Tri t{{at_px(32, 32, 0, 1), at_px(60, 4, zn, 1), at_px(60, 60, zn, 1)}};
    t.p[0] = {0.2f, 0.1f, 0.5f, -1};
    add("w-negative-one", t, {C::Clipped}, "one vertex behind the eye (w = -1): near-plane clipping");
  }
  {
    Tri t{{at_px(32, 32, 0, 1), at_px(60, 4, zn, 1), at_px(60, 60, zn, 1)}};
    t.p[0] = {1, 0.5f, 0, 0};
    add("w-zero", t, {C::Clipped}, "one vertex at infinity (w = 0)");
  }
  {
    Tri t{{at_px(32, 32, 0, 1), at_px(60, 4, zn, 1), at_px(60, 60, zn, 1)}};
    t.p[0] = {0, 0, 0, 0};
    add("vertex-all-zero", t, {C::Degenerate, 0, -1, false}, "one vertex (0, 0, 0, 0)");
  }
  add("sliver-1-subpixel", {{at_px(2, 32.5, zn, 1), at_px(62, 32.5, zn, 1), at_px(62, 32.5 + 1.0 / 512, zn, 1)}},
      {C::Drawn, -1, kSize, true}, "height 1/512 px on a row of pixel centres");
  add("sliver-thinner-than-snap", {{at_px(2, 20.3, zn, 1), at_px(62, 20.3, zn, 1), at_px(62, 20.3 + 1e-4, zn, 1)}},
      {C::Degenerate, 0, -1, false}, "height 1e-4 px: snaps to zero area");
  add("zero-area-collinear", {{at_px(2, 2, zn, 1), at_px(30, 30, zn, 1), at_px(60, 60, zn, 1)}},
      {C::Degenerate, 0, -1, false});
  // Near/far ratio 1e-6: n = 1, f = 1e6, a triangle from eye depth 1.5 to 1e5.
  add("near-far-1e-6", {{perspective(-1, -1, -1.5, 1, 1e6), perspective(1.2, -1.3, -3, 1, 1e6),
                         perspective(0, 9e4, -1e5, 1, 1e6)}},
      {C::Drawn}, "gluPerspective near 1, far 1e6; eye depths 1.5, 3, 1e5");
  add("near-far-1e-6-tiny-near", {{perspective(-1e-6, -1e-6, -2e-6, 1e-6, 1), perspective(1e-6, -1e-6, -2e-6, 1e-6, 1),
                                   perspective(0, 0.4, -0.5, 1e-6, 1)}},
      {C::Drawn}, "near 1e-6, far 1; eye depths 2e-6 and 0.5");
  {
    Tri t{{at_px(4, 4, zn, 1), at_px(60, 8, zn, 1), at_px(30, 60, zn, 1)}};
    t.b = {{{3e38f, 1e30f, 1e-30f, 0}, {-3e38f, -1e30f, 1, 0}, {0, 1e-30f, 1e30f, 0}}};
    RasterExpect ex{C::Drawn};
    ex.check_geometry = false;
    ex.check_b = true;
    add("varyings-huge-range", t, ex, "b = (3e38, 1e30, 1e-30), (-3e38, -1e30, 1), (0, 1e-30, 1e30)");
  }
  {
    Tri t{{at_px(4, 4, zn, 1), at_px(60, 8, zn, 1), at_px(30, 60, zn, 0.5)}};
    t.b = {{{3e38f, 0, 0, 0}, {3e38f, 0, 0, 0}, {-3e38f, 0, 0, 0}}};
    RasterExpect ex{C::Drawn};
    ex.check_geometry = false;
    ex.check_b = true;
    add("varyings-max-float-perspective", t, ex, "b.x = 3e38, 3e38, -3e38 with w = 1, 1, 0.5");
  }
  {
    // Within ±2^126: no clamping, 67 decades between the components.
    Tri t{{at_px(4, 4, zn, 1), at_px(60, 8, zn, 1), at_px(30, 60, zn, 0.25)}};
    t.b = {{{8e37f, 1e-30f, 1e30f, 0}, {-8e37f, 1e30f, -1e-30f, 0}, {1e-37f, -1e30f, 1, 0}}};
    RasterExpect ex{C::Drawn};
    ex.check_geometry = false;
    ex.check_b = true;
    add("varyings-8e37-unclamped", t, ex, "b = (8e37, 1e-30, 1e30), (-8e37, 1e30, -1e-30), (1e-37, -1e30, 1); w 1, 1, 0.25");
  }
  {
    Tri t{{at_px(4, 4, zn, 1), at_px(60, 8, zn, 1), at_px(30, 60, zn, 1)}};
    t.p[1][0] = nan;
    add("nan-position", t, {C::Nonfinite, 0, -1, false}, "x = NaN at one vertex (not a finite input)");
  }
  {
    Tri t{{at_px(4, 4, zn, 1), at_px(60, 8, zn, 1), at_px(30, 60, zn, 1)}};
    t.p[2][3] = inf;
    add("inf-position", t, {C::Nonfinite, 0, -1, false}, "w = inf at one vertex (not a finite input)");
  }
}

}  // namespace cgprog::stability
