// Stability catalogue, groups "heightfield" (height field -> normal map, textures/normalmap.h),
// "tangent" (§8.4 tangent frames, programs/geometry.h) and "lighting" (the §8.5.3 self-shadowing
// programs at grazing light, pow, saturate). See programs/stability.h.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/cg_types.h"
#include "pipeline/lanes.h"
#include "programs/C8_5f_bumpSurfShadowRamp.h"
#include "programs/C8_5f_bumpSurfShadowStep.h"
#include "programs/geometry.h"
#include "programs/stability_internal.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler.h"
#include "textures/texture.h"

namespace cgprog::stability {
namespace {

constexpr double kDegPerRad = 57.29577951308232;
constexpr double kUlp = 0x1p-23;

// ---- height fields -----------------------------------------------------------------------------

struct HeightCase {
  std::string label, input;
  tex::HeightField hf;
  tex::NormalMapOptions opt;
  /// The gradient (dh/ds, dh/dt) the kernel should see at texel (x, y), in double; texels where it
  /// returns false are not checked (the wrap seam of a ramp).
  std::function<bool(int, int, double&, double&)> gradient;
};

tex::HeightField field(int w, int h, const std::function<double(int, int)>& f) {
  tex::HeightField hf;
  hf.width = w, hf.height = h;
  hf.h.resize(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) hf.h[static_cast<size_t>(y) * w + x] = static_cast<float>(f(x, y));
  return hf;
}

/// Forward differences with wrap or clamp, in double, from the stored (float) heights.
std::function<bool(int, int, double&, double&)> forward_gradient(const tex::HeightField& hf, bool wrap) {
  return [hf, wrap](int x, int y, double& gx, double& gy) {
    const int W = hf.width, H = hf.height;
    const int x1 = wrap ? (x + 1) % W : std::min(x + 1, W - 1), y1 = wrap ? (y + 1) % H : std::min(y + 1, H - 1);
    gx = double(hf.at(x1, y)) - hf.at(x, y);
    gy = double(hf.at(x, y1)) - hf.at(x, y);
    return true;
  };
}

std::vector<HeightCase> height_cases() {
  std::vector<HeightCase> v;
  auto add = [&](std::string label, std::string input, tex::HeightField hf, tex::NormalMapOptions o,
                 std::function<bool(int, int, double&, double&)> g = {}) {
    if (!g) g = forward_gradient(hf, o.border == tex::Border::Wrap);
    v.push_back({std::move(label), std::move(input), std::move(hf), o, std::move(g)});
  };
  tex::NormalMapOptions fwd;
  add("flat", "8x8 heights 0, forward, wrap", field(8, 8, [](int, int) { return 0.0; }), fwd);
  tex::NormalMapOptions steep = fwd;
  steep.scale = 1e3f;
  steep.border = tex::Border::Clamp;
  add("steep-ramp-scale-1e3", "8x8 h = x, bump scale 1e3, forward, clamp", field(8, 8, [](int x, int) { return x; }),
      steep);
  add("step-1e4", "8x8 h = 0 | 1e4 at x = 4, forward, wrap",
      field(8, 8, [](int x, int) { return x < 4 ? 0.0 : 1e4; }), fwd);
  tex::NormalMapOptions steep_wrap = fwd;
  steep_wrap.scale = 1e3f;
  add("step-1e30-scale-1e3", "8x8 float h = 0 | 1e30 at x = 4, bump scale 1e3 (n.x ~ 1e33)",
      field(8, 8, [](int x, int) { return x < 4 ? 0.0 : 1e30; }), steep_wrap);
  add("step-max-float", "8x8 float h = -3e38 | 3e38 (difference > FLT_MAX)",
      field(8, 8, [](int x, int y) { return (x + y) % 2 ? 3e38 : -3e38; }), fwd);
  tex::NormalMapOptions huge_scale = fwd;
  huge_scale.scale = 3e38f;
  add("scale-3e38", "8x8 h = x / 7, bump scale 3e38", field(8, 8, [](int x, int) { return x / 7.0; }), huge_scale);
  add("16bit-step-scale-1e3", "8x8 16-bit heights 0 | 65535/65535, bump scale 1e3",
      field(8, 8, [](int x, int) { return x < 4 ? 0.0 : 65535.0 / 65535.0; }), steep_wrap);
  add("16bit-lsb-step", "8x8 16-bit heights 0 | 1/65535 (one code), bump scale 1",
      field(8, 8, [](int x, int) { return x < 4 ? 0.0 : 1.0 / 65535.0; }), fwd);
  add("one-texel", "1x1 height 5, forward, wrap", field(1, 1, [](int, int) { return 5.0; }), fwd);
  add("one-row", "8x1 step 0 | 1, forward, wrap", field(8, 1, [](int x, int) { return x < 4 ? 0.0 : 1.0; }), fwd);
  add("one-column", "1x8 step 0 | 1, forward, wrap", field(1, 8, [](int, int y) { return y < 4 ? 0.0 : 1.0; }), fwd);
  // The smoothing kernels on a ramp of slope 2 (each kernel is scaled to give k), away from the seam.
  for (auto k : {tex::Kernel::Central, tex::Kernel::Sobel, tex::Kernel::Scharr}) {
    tex::NormalMapOptions o = fwd;
    o.kernel = k;
    o.scale = 1e3f;
    const std::string kn(tex::to_string(k));
    add("ramp-" + kn + "-scale-1e3", "8x8 h = 2x, bump scale 1e3, " + kn + " (interior texels)",
        field(8, 8, [](int x, int) { return 2.0 * x; }), o, [](int x, int, double& gx, double& gy) {
          gx = 2.0, gy = 0.0;
          return x >= 1 && x <= 6;
        });
    add("one-row-" + kn, "8x1 h = 2x, " + kn + " (rows wrap onto themselves)",
        field(8, 1, [](int x, int) { return 2.0 * x; }), o, [](int x, int, double& gx, double& gy) {
          gx = 2.0, gy = 0.0;
          return x >= 1 && x <= 6;
        });
  }
  return v;
}

Measurement measure_normals(const HeightCase& hc) {
  const auto n = tex::normals_from_height(hc.hf, hc.opt);
  Measurement m;
  m.finite = true;
  double worst = 0, worst_len = 0;
  int checked = 0;
  for (int y = 0; y < hc.hf.height; ++y)
    for (int x = 0; x < hc.hf.width; ++x) {
      const auto& v = n[static_cast<size_t>(y) * hc.hf.width + x];
      const double r[3] = {v[0], v[1], v[2]};
      if (!finite3(r)) m.finite = false;
      double gx = 0, gy = 0;
      if (!hc.gradient(x, y, gx, gy)) continue;
      ++checked;
      const double s = hc.opt.scale;
      const double want[3] = {-s * gx, (hc.opt.green == tex::Green::Down ? 1 : -1) * s * gy, 1.0};
      const double a = angle_deg(r, want);
      worst = std::isnan(a) ? a : std::max(worst, a);
      worst_len = std::max(worst_len, std::fabs(std::hypot(r[0], r[1], r[2]) - 1.0));
    }
  const auto& c = n[0];
  m.result = "texel (0,0) " + vec(c[0], c[1], c[2]) + "; " + std::to_string(checked) + " texels checked";
  m.error = worst;
  m.holds = worst_len <= 3e-7;
  m.note = "max |len-1| = " + num(worst_len);
  return m;
}

/// make_normal_map (RGB8 + NormalAverage mip chain): every texel of every level decodes to a finite
/// value in [0, 1]; level 0 expands to the reference normal within RGB8 quantization.
Measurement measure_normal_map(const HeightCase& hc, tex::Format format) {
  const tex::Texture2D t = tex::make_normal_map(hc.hf, hc.opt, format, true);
  Measurement m;
  m.finite = true;
  bool in_range = true;
  for (int l = 0; l < t.levels(); ++l)
    for (int y = 0; y < t.level(l).height; ++y)
      for (int x = 0; x < t.level(l).width; ++x) {
        const auto c = t.texel(l, x, y);
        for (int k = 0; k < 3; ++k) {
          if (!std::isfinite(c[static_cast<size_t>(k)])) m.finite = false;
          if (!(c[static_cast<size_t>(k)] >= 0.0f && c[static_cast<size_t>(k)] <= 1.0f)) in_range = false;
        }
      }
  double worst = 0;
  for (int y = 0; y < hc.hf.height; ++y)
    for (int x = 0; x < hc.hf.width; ++x) {
      double gx = 0, gy = 0;
      if (!hc.gradient(x, y, gx, gy)) continue;
      const auto c = t.texel(0, x, y);
      const double r[3] = {(c[0] - 0.5) * 2, (c[1] - 0.5) * 2, (c[2] - 0.5) * 2};
      const double s = hc.opt.scale;
      const double want[3] = {-s * gx, -s * gy, 1.0};
      const double a = angle_deg(r, want);
      worst = std::isnan(a) ? a : std::max(worst, a);
    }
  const auto c = t.texel(0, 0, 0);
  m.result = "texel (0,0) " + vec(c[0], c[1], c[2]) + "; " + std::to_string(t.levels()) + " levels";
  m.error = worst;
  m.holds = in_range;
  if (!in_range) m.note = "a texel outside [0, 1]";
  return m;
}

// ---- tangent frames ----------------------------------------------------------------------------

using vec3 = std::array<float, 3>;

struct TangentCase {
  std::string label, input;
  Mesh mesh;
  vec3 tangent_ref;      ///< the analytic dP/du (before Gram-Schmidt); {0,0,0}: none (fallback expected)
  double cond = 0;       ///< condition number of the first triangle's UV Jacobian (inf when singular)
  size_t degenerate = 0, fallback = 0, split = 0;  ///< the TangentReport counters expected
};

/// Condition number of J = [[ds1, ds2], [dt1, dt2]] (singular values of a 2x2 matrix).
double uv_condition(const Mesh& m) {
  const auto& t = m.texcoords;
  const uint32_t i0 = m.indices[0], i1 = m.indices[1], i2 = m.indices[2];
  const double a = double(t[i1][0]) - t[i0][0], b = double(t[i2][0]) - t[i0][0];
  const double c = double(t[i1][1]) - t[i0][1], d = double(t[i2][1]) - t[i0][1];
  const double f = a * a + b * b + c * c + d * d, det = std::fabs(a * d - b * c);
  if (det == 0) return std::numeric_limits<double>::infinity();
  const double disc = std::sqrt(std::max(0.0, f * f - 4 * det * det));
  const double smax = std::sqrt((f + disc) / 2), smin = det / smax;
  return smax / smin;
}

/// One triangle on the plane map P(u, v) = o + u·Tu + v·Tv, positions computed in double from the
/// (float) texcoords and rounded to float; normals given as n (or computed when n is empty).
Mesh mapped_triangle(std::array<std::array<float, 2>, 3> uv, vec3 Tu, vec3 Tv, float scale,
                     std::vector<vec3> normals) {
  Mesh m;
  for (const auto& p : uv) {
    m.texcoords.push_back({p[0], p[1]});
    vec3 q;
    for (int k = 0; k < 3; ++k)
      q[static_cast<size_t>(k)] = static_cast<float>(scale * (double(p[0]) * Tu[static_cast<size_t>(k)] +
                                                               double(p[1]) * Tv[static_cast<size_t>(k)]));
    m.positions.push_back(q);
  }
  m.normals = std::move(normals);
  m.indices = {0, 1, 2};
  return m;
}

std::vector<TangentCase> tangent_cases() {
  std::vector<TangentCase> v;
  const vec3 X{1, 0, 0}, Y{0, 1, 0}, Z{0, 0, 1};
  const std::vector<vec3> nz(3, Z);
  auto add = [&](std::string label, std::string input, Mesh m, vec3 tref, size_t deg, size_t fb, size_t split) {
    TangentCase c{std::move(label), std::move(input), std::move(m), tref, 0, deg, fb, split};
    c.cond = uv_condition(c.mesh);
    v.push_back(std::move(c));
  };
  add("well-conditioned", "uv (0,0) (1,0) (0,1) on the xy plane", mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1, nz),
      X, 0, 0, 0);
  // A rotated, sheared map: dP/du = (0.6, 0.8, 0), dP/dv = (-0.8, 0.6, 0) + shear.
  add("rotated-sheared", "uv (0.1,0.2) (0.9,0.3) (0.4,0.8); Tu = (0.6,0.8,0), Tv = (-0.5,0.7,0)",
      mapped_triangle({{{0.1f, 0.2f}, {0.9f, 0.3f}, {0.4f, 0.8f}}}, {0.6f, 0.8f, 0}, {-0.5f, 0.7f, 0}, 1, nz),
      {0.6f, 0.8f, 0}, 0, 0, 0);
  add("ill-conditioned-1e-4", "uv (0,0) (1,0) (1,1e-4): a sliver in uv",
      mapped_triangle({{{0, 0}, {1, 0}, {1, 1e-4f}}}, X, Y, 1, nz), X, 0, 0, 0);
  add("nearly-collinear-uv-1e-7", "uv (0,0) (1,0) (0.5,1e-7)",
      mapped_triangle({{{0, 0}, {1, 0}, {0.5f, 1e-7f}}}, X, Y, 1, nz), X, 0, 0, 0);
  add("huge-positions-1e30", "the well-conditioned triangle scaled by 1e30",
      mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1e30f, nz), X, 0, 0, 0);
  add("tiny-positions-1e-30", "the well-conditioned triangle scaled by 1e-30",
      mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1e-30f, nz), X, 0, 0, 0);
  {
    Mesh m = mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1, nz);
    m.texcoords = {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}};
    add("zero-uv-area", "positions (0,0,0) (1,0,0) (0,1,0), every uv (0.5,0.5)", m, {0, 0, 0}, 1, 3, 0);
  }
  {
    Mesh m = mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1, nz);
    m.texcoords = {{0, 0}, {1, 1}, {2, 2}};
    add("collinear-uv", "uv (0,0) (1,1) (2,2)", m, {0, 0, 0}, 1, 3, 0);
  }
  {
    Mesh m = mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1, nz);
    m.texcoords = {{0, 0}, {0, 0}, {1, 0}};
    add("repeated-uv", "uv (0,0) (0,0) (1,0)", m, {0, 0, 0}, 1, 3, 0);
  }
  {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    m.texcoords = {{0, 0}, {1, 0}, {0, 1}};
    m.indices = {0, 1, 2};
    add("zero-area-collinear", "positions (0,0,0) (1,0,0) (2,0,0), uv (0,0) (1,0) (0,1), normals computed", m, X, 0,
        0, 0);
  }
  {
    Mesh m;
    m.positions = {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
    m.texcoords = {{0, 0}, {1, 0}, {0, 1}};
    m.indices = {0, 1, 2};
    add("zero-area-point", "three positions (1,2,3), uv (0,0) (1,0) (0,1), normals computed", m, {0, 0, 0}, 0, 3, 0);
  }
  {
    // Two triangles sharing the edge v1-v2, the second with mirrored u (a mirrored UV seam).
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}};
    m.normals = {Z, Z, Z, Z};
    m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 0}};
    m.indices = {0, 1, 2, 1, 3, 2};
    add("mirrored-uv", "two triangles sharing an edge, u mirrored across it", m, {0, 0, 0}, 0, 0, 2);
  }
  {
    // The given normal almost along dP/du: Gram-Schmidt cancels all but 1e-6 of T.
    const float e = 1e-6f;
    const float l = static_cast<float>(1.0 / std::sqrt(1.0 + double(e) * e));
    const vec3 n{l, 0, e * l};
    add("tangent-nearly-parallel-normal", "dP/du = (1,0,0), given N = normalize(1, 0, 1e-6)",
        mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1, {n, n, n}), X, 0, 0, 0);
  }
  add("tangent-parallel-normal", "dP/du = (1,0,0), given N = (1,0,0)",
      mapped_triangle({{{0, 0}, {1, 0}, {0, 1}}}, X, Y, 1, {X, X, X}), {0, 0, 0}, 0, 3, 0);
  return v;
}

Measurement measure_tangents(const TangentCase& tc) {
  Mesh m = tc.mesh;
  const TangentReport rep = compute_tangents(m);
  Measurement out;
  out.finite = true;
  bool unit = true, perpendicular = true;
  double worst = 0;
  for (size_t i = 0; i < m.tangents.size(); ++i) {
    const auto& t = m.tangents[i];
    const auto& n = m.normals[i];
    const double r[3] = {t[0], t[1], t[2]};
    if (!finite3(r)) out.finite = false;
    if (std::fabs(std::hypot(r[0], r[1], r[2]) - 1.0) > 1e-6) unit = false;
    const double nn = std::hypot(double(n[0]), double(n[1]), double(n[2]));
    if (std::fabs((r[0] * n[0] + r[1] * n[1] + r[2] * n[2]) / nn) > 1e-6) perpendicular = false;
    if (tc.tangent_ref[0] != 0 || tc.tangent_ref[1] != 0 || tc.tangent_ref[2] != 0) {
      // The reference: dP/du, Gram-Schmidt against the (float) normal, in double.
      const double tu[3] = {tc.tangent_ref[0], tc.tangent_ref[1], tc.tangent_ref[2]};
      const double nd[3] = {n[0] / nn, n[1] / nn, n[2] / nn};
      const double dn = tu[0] * nd[0] + tu[1] * nd[1] + tu[2] * nd[2];
      const double want[3] = {tu[0] - dn * nd[0], tu[1] - dn * nd[1], tu[2] - dn * nd[2]};
      const double a = angle_deg(r, want);
      worst = std::isnan(a) ? a : std::max(worst, a);
    }
  }
  const auto& t0 = m.tangents.empty() ? vec3{NAN, NAN, NAN} : m.tangents[0];
  out.result = "T0 " + vec(t0[0], t0[1], t0[2]) + "; degenerate " + std::to_string(rep.degenerate_uv_triangles) +
               ", fallback " + std::to_string(rep.fallback_vertices) + ", split " + std::to_string(rep.split_vertices);
  out.error = worst;
  const bool counters = rep.degenerate_uv_triangles == tc.degenerate && rep.fallback_vertices == tc.fallback &&
                        rep.split_vertices == tc.split;
  out.holds = unit && perpendicular && counters;
  out.note = "cond(J) = " + num(tc.cond) + (unit ? "" : "; T not unit") + (perpendicular ? "" : "; T not ⟂ N") +
             (counters ? "" : "; report counters differ");
  return out;
}

// ---- lighting ------------------------------------------------------------------------------------

struct NullCtx {
  template <class V>
  void record(const char*, const V&) {}
};

/// The bumped normal of the lighting cases: n = normalize(0.5, 0, 1) (tilted towards +x, where the
/// light is), stored in a 1x1 RGB32F normal map so expand(tex2D) returns it to float rounding.
struct LightingSetup {
  tex::Texture2D normal_map;
  tex::TextureCube cube = tex::make_normalization_cube(32);
  double n[3];
  LightingSetup() {
    const double l = std::sqrt(1.25);
    n[0] = 0.5 / l, n[1] = 0, n[2] = 1 / l;
    normal_map = tex::Texture2D::from_floats(
        tex::Format::RGB32F, 1, 1,
        {static_cast<float>(0.5 * n[0] + 0.5), static_cast<float>(0.5 * n[1] + 0.5), static_cast<float>(0.5 * n[2] + 0.5)});
  }
};

/// The exact value of a form on the exact normalized light (double): step or ramp.
double exact_lighting(bool ramp, const double (&n)[3], double x, double y, double z) {
  const double len = std::sqrt(x * x + y * y + z * z);
  if (len == 0) return 0.0;  // no light direction: unlit
  const double l[3] = {x / len, y / len, z / len};
  const double d = std::max(0.0, n[0] * l[0] + n[1] * l[1] + n[2] * l[2]);
  if (ramp) return std::clamp(8.0 * l[2], 0.0, 1.0) * d;
  return l[2] > 0 ? d : 0.0;
}

template <class P>
float run_lighting(const LightingSetup& s, const std::string& method, float x, float y, float z) {
  typename P::Uniforms u;
  u.normalMap.texture = &s.normal_map;
  u.normalMap.state.min_filter = u.normalMap.state.mag_filter = tex::Filter::Nearest;
  if (method == "texcube:math") u.normalizeCube.method = tex::NormalizeMethod::Math;
  else if (method == "texcube:reference") u.normalizeCube.method = tex::NormalizeMethod::Reference;
  else u.normalizeCube.texture = &s.cube;
  typename P::template Input<float> in;
  in.normalMapTexCoord = {0.5f, 0.5f};
  in.lightDir = {x, y, z};
  NullCtx ctx;
  return P::template main<float>(in, u, ctx).x;
}

}  // namespace

void add_heightfield_cases(Catalogue& cat) {
  for (auto& hc : height_cases()) {
    auto shared = std::make_shared<HeightCase>(std::move(hc));
    {
      CaseDef d = new_case("heightfield", shared->label, "normals_from_height", shared->input,
                            "normals_from_height (" + std::string(tex::to_string(shared->opt.kernel)) + ")");
      d.c.expect = accurate(2 * kUlp * kDegPerRad, "deg",
                            "every normal finite and unit (|len-1| <= 3e-7), within 2 ulp of the double normal of the "
                            "kernel's gradient");
      d.measure = [shared] { return measure_normals(*shared); };
      cat.push_back(std::move(d));
    }
    {
      // RGB8: each channel rounded to 1/255, so n is off by <= 1/255 per component: <= 0.4 deg.
      CaseDef d = new_case("heightfield", shared->label, "make_normal_map-rgb8", shared->input,
                            "make_normal_map rgb8 + normal_average mips");
      d.c.expect = accurate(0.4, "deg", "every texel of every level finite in [0, 1]; level 0 within RGB8 rounding");
      d.measure = [shared] { return measure_normal_map(*shared, tex::Format::RGB8); };
      cat.push_back(std::move(d));
    }
  }
}

void add_tangent_cases(Catalogue& cat) {
  for (auto& tc : tangent_cases()) {
    auto shared = std::make_shared<TangentCase>(std::move(tc));
    CaseDef d = new_case("tangent", shared->label, "compute_tangents",
                         shared->input + "; cond(J) = " + num(shared->cond),
                          "compute_tangents (§8.4)");
    const std::string counters = "report: degenerate " + std::to_string(shared->degenerate) + ", fallback " +
                                 std::to_string(shared->fallback) + ", split " + std::to_string(shared->split);
    const bool has_ref = shared->tangent_ref != vec3{0, 0, 0};
    if (has_ref && std::isfinite(shared->cond)) {
      // Rounding the positions to float (2^-24 relative) moves the computed T by up to cond(J) times
      // that, plus the float result's own rounding.
      const double bound = (4 * shared->cond * 0x1p-24 + 2 * kUlp) * kDegPerRad;
      d.c.expect = accurate(bound, "deg",
                            "T finite, unit, ⟂ N; angle to dP/du (Gram-Schmidt on N) <= (4 cond(J) 2^-24 + 2 ulp) rad; " +
                                counters);
    } else if (has_ref) {
      d.c.expect = accurate(2 * kUlp * kDegPerRad, "deg", "T finite, unit, ⟂ N, along dP/du; " + counters);
    } else {
      d.c.expect = robust("T finite, unit, ⟂ N (the perpendicular fallback); " + counters, "deg");
    }
    d.measure = [shared] { return measure_tangents(*shared); };
    cat.push_back(std::move(d));
  }
}

void add_lighting_cases(Catalogue& cat) {
  auto setup = std::make_shared<LightingSetup>();
  // Light (1, 0, z) with z -> 0 from both sides, the light at the vertex (zero vector).
  const float zs[] = {1e-3f, 1e-7f, 1e-30f, 0.0f, -0.0f, -1e-30f, -1e-7f, -1e-3f};
  struct M {
    std::string label;
    double zeta;  // abs error of the light's components as the program sees them
  };
  // Math/reference: 2^-23 (range compression + expand); the 32² Toolkit cube: its angle bound
  // (1.2 deg = 0.021 rad) plus the byte bias of floor(128 + 127 n) (<= 1/127).
  const M methods[] = {{"texcube:math", 0x1p-22}, {"texcube:reference", 0x1p-22}, {"cube:32:linear:rgb8:toolkit", 0.03}};
  for (bool ramp : {false, true})
    for (const auto& m : methods) {
      const std::string form = ramp ? "C8_5f_bumpSurfShadowRamp" : "C8_5f_bumpSurfShadowStep";
      auto add = [&](const std::string& label, float x, float y, float z, Expectation e,
                     std::function<bool(float)> documented_check) {
        CaseDef d = new_case("lighting", label, std::string(ramp ? "ramp" : "step") + "/" + m.label,
                      "lightDir " + vec(x, y, z) + ", N = normalize(0.5, 0, 1)",
                              form + " with " + m.label);
        d.c.expect = std::move(e);
        d.measure = [setup, ramp, mlabel = m.label, x, y, z, documented_check] {
          const float got = ramp ? run_lighting<C8_5f_bumpSurfShadowRamp>(*setup, mlabel, x, y, z)
                                 : run_lighting<C8_5f_bumpSurfShadowStep>(*setup, mlabel, x, y, z);
          Measurement r;
          r.result = num(got);
          r.finite = std::isfinite(got);
          r.error = std::fabs(got - exact_lighting(ramp, setup->n, x, y, z));
          r.holds = got >= 0.0f && got <= 1.0f && (!documented_check || documented_check(got));
          return r;
        };
        cat.push_back(std::move(d));
      };
      for (float z : zs) {
        // Away from the horizon the form is smooth: error <= a few times the light's error. Within
        // zeta of it the step may flip (light.z's sign is below the method's resolution) by up to
        // the full max(dot(N, L), 0) ≈ 0.447; the ramp's slope 8 bounds its error by 8 zeta + zeta.
        const double jump = std::sqrt(0.2);  // max(dot(N, (1, 0, 0)), 0) = 0.5 / sqrt(1.25)
        double bound = ramp ? 10 * m.zeta : 3 * m.zeta;
        if (!ramp && std::fabs(double(z)) <= m.zeta) bound += jump;
        char label[32];
        std::snprintf(label, sizeof label, "grazing-z%s%g", std::signbit(z) ? "-" : "+", std::fabs(double(z)));
        add(label, 1, 0, z,
            accurate(bound, "abs", "finite in [0, 1]; |color - exact| <= " + num(bound) +
                                       (!ramp && std::fabs(double(z)) <= m.zeta ? " (may flip at the horizon)" : "")),
            {});
      }
      // Light exactly at the vertex: lightDir = 0.
      if (m.label.rfind("cube:", 0) == 0) {
        auto s = setup;
        const bool rp = ramp;
        const std::string ml = m.label;
        add("light-at-vertex", 0, 0, 0,
            documented("the cube's zero-vector answer (+Z centre): lit as if the light were overhead, the same "
                       "value as lightDir (0, 0, 1)",
                       "abs"),
            [s, rp, ml](float got) {
              const float overhead = rp ? run_lighting<C8_5f_bumpSurfShadowRamp>(*s, ml, 0, 0, 1)
                                        : run_lighting<C8_5f_bumpSurfShadowStep>(*s, ml, 0, 0, 1);
              return got == overhead;
            });
      } else {
        add("light-at-vertex", 0, 0, 0, documented("0 (zero vector normalizes to 0: unlit), finite", "abs"),
            [](float got) { return got == 0.0f; });
      }
    }

  // pow and saturate on single floats and on the native SIMD lanes (the programs' helpers).
  struct Scalar {
    std::string label;
    float a, b;
    float want;
    bool is_pow;
  };
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const Scalar scalars[] = {
      {"pow(0, 8)", 0, 8, 0, true},          {"pow(-0, 8)", -0.0f, 8, 0, true},
      {"pow(0, 0)", 0, 0, 1, true},          {"pow(1e-6, 8)", 1e-6f, 8, 0, true},
      {"pow(0.5, 8)", 0.5f, 8, 0.00390625f, true}, {"pow(1, NaN)", 1, nan, 1, true},
      {"pow(NaN, 0)", nan, 0, 1, true},      {"saturate(NaN)", nan, 0, 0, false},
      {"saturate(inf)", inf, 0, 1, false},   {"saturate(-inf)", -inf, 0, 0, false},
      {"saturate(1e-40)", 1e-40f, 0, 1e-40f, false}, {"saturate(-0)", -0.0f, 0, 0, false},
      {"saturate(2)", 2, 0, 1, false},
  };
  for (const auto& s : scalars)
    for (bool lanes : {false, true}) {
      CaseDef d = new_case("lighting", s.label, (lanes ? "simd-lanes" : "float"), s.label,
                            std::string(s.is_pow ? "cg::pow" : "cg::saturate") +
                                (lanes ? " (SimdLanes, every lane)" : " (float)"));
      d.c.expect = accurate(0, "abs",
                            "exactly " + num(s.want) + (s.is_pow ? " (C pow rules)" : " (saturate: NaN -> 0, documented)"));
      d.measure = [s, lanes] {
        float got = 0;
        bool same = true;
        if (!lanes) {
          got = s.is_pow ? cg::pow(s.a, s.b) : cg::saturate(s.a);
        } else {
          using L = cg::SimdLanes<cg::kNativeLanes>;
          const L r = s.is_pow ? cg::pow(L(s.a), L(s.b)) : cg::saturate(L(s.a));
          alignas(64) float o[cg::kNativeLanes];
          cg::store_lanes(r, o);
          got = o[0];
          for (float v : o) same = same && (v == got || (std::isnan(v) && std::isnan(got)));
        }
        Measurement m;
        m.result = num(got);
        m.finite = std::isfinite(got);
        m.error = std::fabs(double(got) - s.want);
        m.holds = same;
        return m;
      };
      cat.push_back(std::move(d));
    }
}

}  // namespace cgprog::stability
