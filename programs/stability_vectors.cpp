// Stability catalogue, groups "vectors" and "cube": every normalization method on hard vectors, and
// the cube map's face selection on ties. See programs/stability.h.
//
// Each method states where it claims to work and how well (claim() and methods() below, from the
// method's documentation in textures/normalizers.h and textures/README.md); an input inside that
// range gets an Accurate expectation with the method's bound, an input outside it the documented
// behaviour (e.g. Float: "dot(v, v) overflows to inf, so 1/sqrt gives 0 and the result is (0, 0, 0)").
// The classification uses only the input, so every expectation exists before anything is measured.
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "programs/stability_internal.h"
#include "textures/normalizers.h"
#include "textures/normcube.h"
#include "textures/sampler.h"
#include "textures/texture.h"

namespace cgprog::stability {
namespace {

constexpr double kDegPerRad = 57.29577951308232;
constexpr double kUlp = 0x1p-23;  // float epsilon
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct VecInput {
  std::string label;
  float x, y, z;
};

/// The hard vectors of issue #7 (and the seed's (3, 1.5, 0.9)).
std::vector<VecInput> vector_inputs() {
  const float up = std::nextafter(1.0f, 2.0f), down = std::nextafter(1.0f, 0.0f);
  return {
      {"seed", 3.0f, 1.5f, 0.9f},
      {"axis+x", 1, 0, 0}, {"axis-x", -1, 0, 0}, {"axis+y", 0, 1, 0},
      {"axis-y", 0, -1, 0}, {"axis+z", 0, 0, 1}, {"axis-z", 0, 0, -1},
      {"zero", 0, 0, 0},
      {"negative-zero", -0.0f, -0.0f, -0.0f},
      {"denormal-1e-40", 1e-40f, 1e-40f, 1e-40f},
      {"tiny-1e-30", 3e-30f, 1.5e-30f, 0.9e-30f},
      {"tiny-1e-20", 3e-20f, 1.5e-20f, 0.9e-20f},  // dot = 1.2e-39: a denormal sum
      {"huge-1e30", 3e30f, 1.5e30f, 0.9e30f},
      {"huge-3e38", 3e38f, 1.5e38f, 0.9e38f},  // |v| > FLT_MAX
      {"mixed-1e20-1-1e-20", 1e20f, 1.0f, 1e-20f},
      {"nan-x", kNaN, 1.0f, 0.0f},
      {"inf-x", kInf, 0.0f, 0.0f},
      {"inf-x-neg-inf-y", kInf, -kInf, 1.0f},
      {"edge-xy", 1, 1, 0},
      {"edge-xy-x+ulp", up, 1, 0},
      {"edge-xy-x-ulp", down, 1, 0},
      {"corner", 1, 1, 1},
      {"corner-z-ulp", 1, 1, down},
      {"corner-z+ulp", 1, 1, up},
      {"corner-neg", -1, -1, -1},
  };
}

// ---- the methods and their claims --------------------------------------------------------------

enum class Outcome {
  Accurate,   // finite unit vector within the method's bounds
  Zero,       // (±0, ±0, ±0)
  NonFinite,  // some component inf or NaN
  AllNaN,     // every component NaN
  Raw,        // the input unchanged (bit for bit, NaN as NaN)
  Formula,    // exactly the fp32 formula's bits (documented semantics outside the accurate range)
  Saturated,  // finite, every component in [-2, 2) (Cg fixed)
  InfAxes,    // Reference on infinite components: the unit vector along the infinite ones
  CubeCentre, // the cube map's documented zero/NaN answer: the same bits as sampling (0, 0, 1)
  Bounded,    // finite, every component in [-1.01, 1.01] (the cube map on inf/inf face coordinates)
  Reported,   // outside every claim with no sharper documentation: reported, only no crash required
};

struct Method {
  std::string label;
  double angle_deg;  // angular bound where Accurate
  double len;        // |length - 1| bound where Accurate
};

/// Properties of the float input, as the fp32 formula would see them (no method is run here).
struct Props {
  bool nan = false, inf = false, zero = false;
  double maxabs = 0;
  float dot_f = 0;  // x*x + y*y + z*z summed in float, left to right
};
Props props(const VecInput& v) {
  Props p;
  p.nan = std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z);
  p.inf = std::isinf(v.x) || std::isinf(v.y) || std::isinf(v.z);
  p.zero = v.x == 0 && v.y == 0 && v.z == 0;
  p.maxabs = std::fmax(std::fabs(double(v.x)), std::fmax(std::fabs(double(v.y)), std::fabs(double(v.z))));
  // volatile: the value the program's own float arithmetic gives (no contraction, no excess precision).
  volatile float xx = v.x * v.x, yy = v.y * v.y, zz = v.z * v.z;
  volatile float d = xx + yy;
  d = d + zz;
  p.dot_f = d;
  return p;
}

/// The fp32 range where dot(v, v) neither overflows nor loses the smaller squares to underflow:
/// max |component| in [2^-50, 2^62] (then every square that matters is a normal float, and
/// 3 * 2^124 < FLT_MAX).
bool fp32_dot_in_range(const Props& p) { return !p.nan && !p.inf && p.maxabs >= 0x1p-50 && p.maxabs <= 0x1p62; }

/// What `method` is documented to do on `in`.
Outcome claim(const std::string& m, const VecInput& in) {
  const Props p = props(in);
  if (m == "math:none") return Outcome::Raw;
  if (m == "math:fixed") {
    // s1.10: a length above sqrt(2 - 2^-10) saturates; resolution 2^-10 needs max |c| >= 0.25.
    const double d = double(in.x) * in.x + double(in.y) * in.y + double(in.z) * in.z;
    if (!p.nan && !p.inf && d < 2.0 - 0x1p-10 && p.maxabs >= 0.25) return Outcome::Accurate;
    return Outcome::Saturated;
  }
  if (m == "math:half") {
    if (p.nan) return Outcome::NonFinite;
    if (!p.inf && p.maxabs >= 0.125 && p.maxabs <= 128.0) return Outcome::Accurate;
    // fp16 overflow (a component or dot(v, v) > 65504) gives inf * 0 = NaN; underflow to 0 gives 0 * inf.
    if (p.inf || p.maxabs >= 65520.0 || p.maxabs < 0x1p-25) return Outcome::NonFinite;
    return Outcome::Reported;
  }
  if (m == "math:reference") {
    if (p.nan) return Outcome::AllNaN;
    if (p.zero) return Outcome::Zero;
    if (p.inf) return Outcome::InfAxes;
    return Outcome::Accurate;  // scaled: every finite non-zero float vector
  }
  if (m == "texcube:reference") {
    if (p.nan) return Outcome::AllNaN;
    if (p.zero) return Outcome::Zero;
    if (p.inf) return Outcome::NonFinite;  // inf / inf
    return Outcome::Accurate;  // double holds every float's square
  }
  if (m.rfind("cube:", 0) == 0) {
    if (p.nan || p.zero) return Outcome::CubeCentre;
    if (p.inf) return Outcome::Bounded;
    return Outcome::Accurate;  // a direction lookup: any finite non-zero vector
  }
  // Float-formula methods: math:float, rsqrt, rsqrt-newton, bit-trick, texcube:math.
  if (fp32_dot_in_range(p) && !p.zero) return Outcome::Accurate;
  const bool sampler = m == "texcube:math";
  if (p.nan) return sampler ? Outcome::AllNaN : Outcome::NonFinite;
  if (sampler) {
    // textures/README.md: d == 0 (including underflow) gives n = 0; d = inf gives 1/sqrt(inf) = 0.
    if (p.inf) return Outcome::NonFinite;  // inf * 0
    if (p.dot_f == 0.0f || std::isinf(p.dot_f)) return Outcome::Zero;
    return Outcome::Formula;
  }
  if (m == "math:float") return Outcome::Formula;  // GPU semantics: whatever v * (1/sqrt(dot)) gives in fp32
  if (p.inf) return Outcome::NonFinite;
  if (m == "math:rsqrt") {
    if (std::isinf(p.dot_f)) return Outcome::Zero;   // rsqrt(inf) = 0
    if (p.dot_f == 0.0f) return Outcome::NonFinite;  // rsqrt(0) = inf; 0 * inf = NaN
  }
  if (m == "math:rsqrt-newton" && (std::isinf(p.dot_f) || p.dot_f == 0.0f))
    return Outcome::NonFinite;  // the Newton step 1.5 - 0.5 d r² is inf * 0 = NaN at both ends
  if (m == "math:bit-trick" && std::isinf(p.dot_f)) return Outcome::NonFinite;  // 1.5 - 0.5 inf y² = -inf
  // bit-trick with d = 0: v times the magic constant's ~3e19, finite and not unit; a denormal dot: the
  // estimate's accuracy is unspecified. Reported only.
  return Outcome::Reported;
}

std::string outcome_text(Outcome o, const Method& m) {
  switch (o) {
    case Outcome::Accurate:
      return "finite unit vector: angle <= " + num(m.angle_deg) + " deg, |len-1| <= " + num(m.len);
    case Outcome::Zero: return "(0, 0, 0): documented zero/underflow/overflow answer";
    case Outcome::NonFinite: return "inf or NaN, as the formula gives (documented)";
    case Outcome::AllNaN: return "NaN in every component (NaN propagates)";
    case Outcome::Raw: return "v unchanged (not a normalization)";
    case Outcome::Formula: return "exactly the fp32 formula v * (1/sqrt(dot(v,v))): documented GPU semantics";
    case Outcome::Saturated: return "finite, components in [-2, 2): s1.10 saturates (documented)";
    case Outcome::InfAxes: return "unit vector along the infinite components";
    case Outcome::CubeCentre: return "+Z face centre: the same bits as texCUBE(0, 0, 1) (documented)";
    case Outcome::Bounded: return "finite, components in [-1.01, 1.01]";
    case Outcome::Reported: return "outside every claim: reported only (no crash)";
  }
  return "";
}

// ---- running a method ---------------------------------------------------------------------------

/// The cube textures, built once per run (shared by the cases that use them).
struct Cubes {
  tex::TextureCube toolkit32 = tex::make_normalization_cube(32);
};

/// What the program sees: expand(texCUBE(sampler, v)) for the sampler methods, normalize_one for math.
std::array<float, 3> run_method(const std::string& m, const VecInput& in, const Cubes& cubes) {
  if (m.rfind("math:", 0) == 0) {
    tex::MathNormalize mn{};
    tex::parse(m.substr(5), mn);
    return tex::normalize_one(mn, in.x, in.y, in.z);
  }
  tex::SamplerCube s;
  if (m == "texcube:math") s.method = tex::NormalizeMethod::Math;
  else if (m == "texcube:reference") s.method = tex::NormalizeMethod::Reference;
  else {
    s.texture = &cubes.toolkit32;
    const bool nearest = m.find("nearest") != std::string::npos;
    s.state.min_filter = s.state.mag_filter = nearest ? tex::Filter::Nearest : tex::Filter::Linear;
  }
  float out[4];
  tex::sampleCube(s, &in.x, &in.y, &in.z, 1, out);
  // The programs' expand(): (c - 0.5) * 2, in float.
  return {(out[0] - 0.5f) * 2.0f, (out[1] - 0.5f) * 2.0f, (out[2] - 0.5f) * 2.0f};
}

/// The documented fp32 formula, evaluated as the documentation states it (the oracle for Formula).
std::array<float, 3> fp32_formula(const VecInput& in) {
  volatile float d = in.x * in.x + in.y * in.y;
  d = d + in.z * in.z;
  volatile float r = 1.0f / std::sqrt(static_cast<float>(d));
  return {in.x * r, in.y * r, in.z * r};
}

bool same_bits(float a, float b) { return (std::isnan(a) && std::isnan(b)) || std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b); }

Measurement measure_vector(const std::string& label, const Method& method, Outcome outcome, const VecInput& in,
                           const Cubes& cubes) {
  const std::array<float, 3> r = run_method(label, in, cubes);
  Measurement m;
  m.result = vec(r[0], r[1], r[2]);
  m.finite = std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]);
  const double res[3] = {r[0], r[1], r[2]};
  const double ref[3] = {in.x, in.y, in.z};
  m.error = angle_deg(res, ref);
  const double len = m.finite ? std::hypot(double(r[0]), double(r[1]), double(r[2])) : NAN;
  if (std::isfinite(len)) m.note = "|len-1| = " + num(std::fabs(len - 1.0));
  switch (outcome) {
    case Outcome::Accurate:
      m.holds = std::fabs(len - 1.0) <= method.len;
      break;
    case Outcome::Zero: m.holds = r[0] == 0 && r[1] == 0 && r[2] == 0; break;
    case Outcome::NonFinite: m.holds = !m.finite; break;
    case Outcome::AllNaN: m.holds = std::isnan(r[0]) && std::isnan(r[1]) && std::isnan(r[2]); break;
    case Outcome::Raw: m.holds = same_bits(r[0], in.x) && same_bits(r[1], in.y) && same_bits(r[2], in.z); break;
    case Outcome::Formula: {
      auto f = fp32_formula(in);
      if (label == "texcube:math")  // the sampler range-compresses, the program expands
        for (float& c : f) c = (0.5f * c + 0.5f - 0.5f) * 2.0f;
      m.holds = same_bits(r[0], f[0]) && same_bits(r[1], f[1]) && same_bits(r[2], f[2]);
      break;
    }
    case Outcome::Saturated:
      m.holds = m.finite && std::fabs(r[0]) <= 2.0f && std::fabs(r[1]) <= 2.0f && std::fabs(r[2]) <= 2.0f;
      break;
    case Outcome::InfAxes: {
      const int k = std::isinf(in.x) + std::isinf(in.y) + std::isinf(in.z);
      const double e = 1.0 / std::sqrt(double(k));
      const double want[3] = {std::isinf(in.x) ? std::copysign(e, in.x) : 0.0,
                              std::isinf(in.y) ? std::copysign(e, in.y) : 0.0,
                              std::isinf(in.z) ? std::copysign(e, in.z) : 0.0};
      m.holds = true;
      for (int c = 0; c < 3; ++c) m.holds = m.holds && std::fabs(res[c] - want[c]) <= 1e-7;
      m.error = angle_deg(res, want);
      break;
    }
    case Outcome::CubeCentre: {
      const VecInput pz{"", 0, 0, 1};
      const auto c = run_method(label, pz, cubes);
      m.holds = same_bits(r[0], c[0]) && same_bits(r[1], c[1]) && same_bits(r[2], c[2]);
      break;
    }
    case Outcome::Bounded:
      m.holds = m.finite && std::fabs(r[0]) <= 1.01f && std::fabs(r[1]) <= 1.01f && std::fabs(r[2]) <= 1.01f;
      break;
    case Outcome::Reported: m.holds = true; break;
  }
  return m;
}

/// The methods with their accuracy bounds where they claim to work.
///   Float-formula methods: the direction changes only by the three final products (<= 0.5 ulp each),
///     so the angle is below 2 ulp = 1.4e-5 deg; the length error is that of the reciprocal square root:
///     Float ~4 ulp; rsqrtss |rel| <= 1.5 * 2^-12; one Newton step squares it (plus rounding); the
///     0x5f3759df trick after one step 1.75e-3.
///   texCUBE stand-ins add the range compression 0.5n + 0.5 and the programs' expand (<= 2^-23 abs).
///   Half: inputs rounded to fp16 (2^-11 relative) and every operation after: <= 0.1 deg, 3e-3.
///   Fixed: resolution 2^-10 on components >= 0.25: <= 0.25 deg, 4e-3.
///   Cube 32² RGB8 Toolkit: the maximum over a dense sweep of directions (every texel centre, edge
///     and corner of every face, 8 samples per texel: 1.105 deg linear, 2.810 deg nearest, |len-1|
///     <= 0.009; measured through tex::sampleCube) rounded up.
std::vector<Method> methods() {
  const double a = 2 * kUlp * kDegPerRad;
  return {
      {"math:float", a, 5e-7},
      {"math:reference", kUlp * kDegPerRad, 3e-7},
      {"math:rsqrt", a, 4e-4},
      {"math:rsqrt-newton", a, 1e-6},
      {"math:bit-trick", a, 2e-3},
      {"math:half", 0.1, 3e-3},
      {"math:fixed", 0.25, 4e-3},
      {"math:none", 0.0, 0.0},
      {"texcube:math", 4 * kUlp * kDegPerRad, 1e-6},
      {"texcube:reference", 3 * kUlp * kDegPerRad, 6e-7},
      {"cube:32:linear:rgb8:toolkit", 1.2, 0.02},
      {"cube:32:nearest:rgb8:toolkit", 3.0, 0.02},
  };
}

// ---- cube face selection ---------------------------------------------------------------------

/// The documented tie rule (textures/sampler.h), written out here as the test oracle: Z if
/// |rz| >= |rx| and |rz| >= |ry|, else Y if |ry| >= |rx|, else X; the sign of the major
/// component picks + or - (a zero major component counts as +); zero or NaN: +Z.
int documented_face(float x, float y, float z) {
  if (std::isnan(x) || std::isnan(y) || std::isnan(z)) return 4;
  const float ax = std::fabs(x), ay = std::fabs(y), az = std::fabs(z);
  if (ax == 0 && ay == 0 && az == 0) return 4;
  if (az >= ax && az >= ay) return z >= 0 ? 4 : 5;
  if (ay >= ax) return y >= 0 ? 2 : 3;
  return x >= 0 ? 0 : 1;
}
constexpr const char* kFaceNames[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};

/// A 1x1 cube whose face f holds R = 40 f / 255: sampling it (NEAREST) tells which face the real
/// sampler chose.
tex::TextureCube face_id_cube() {
  std::array<tex::Texture2D, 6> faces;
  for (int f = 0; f < 6; ++f)
    faces[static_cast<size_t>(f)] = tex::Texture2D::from_floats(tex::Format::RGB8, 1, 1, {40.0f * f / 255.0f, 0, 0});
  return tex::TextureCube(std::move(faces));
}

struct TieInput {
  std::string label;
  float x, y, z;
};

std::vector<TieInput> tie_inputs() {
  std::vector<TieInput> v;
  // Edges and corners with every sign, then each tied component one ulp up and down.
  const float s[2] = {1.0f, -1.0f};
  std::vector<TieInput> base;
  for (float a : s)
    for (float b : s) {
      base.push_back({"edge-xy", a, b, 0});
      base.push_back({"edge-xz", a, 0, b});
      base.push_back({"edge-yz", 0, a, b});
      for (float c : s) base.push_back({"corner", a, b, c});
    }
  auto sgn = [](float f) { return std::string(std::signbit(f) ? "-" : "+"); };
  for (const auto& b : base) {
    const std::string name = b.label + "(" + sgn(b.x) + sgn(b.y) + sgn(b.z) + ")";
    v.push_back({name, b.x, b.y, b.z});
    const float c[3] = {b.x, b.y, b.z};
    static const char* axis = "xyz";
    for (int k = 0; k < 3; ++k) {
      if (c[k] == 0) continue;
      for (int dir = 0; dir < 2; ++dir) {
        float p[3] = {c[0], c[1], c[2]};
        // One ulp larger or smaller in magnitude.
        p[k] = std::nextafter(p[k], dir == 0 ? std::copysign(2.0f, p[k]) : 0.0f);
        v.push_back({name + "-" + axis[k] + (dir == 0 ? "+ulp" : "-ulp"), p[0], p[1], p[2]});
      }
    }
  }
  // Zero major components and signed zeros: the sign of a zero counts as +.
  v.push_back({"zero", 0, 0, 0});
  v.push_back({"negative-zero", -0.0f, -0.0f, -0.0f});
  v.push_back({"nan", kNaN, 1, 1});
  v.push_back({"edge-x-negz-zero", 1, 0, -0.0f});
  v.push_back({"tiny-tie", 1e-40f, 1e-40f, 1e-40f});
  v.push_back({"huge-tie", 3e38f, 3e38f, -3e38f});
  return v;
}

}  // namespace

void add_vector_cases(Catalogue& cat) {
  auto cubes = std::make_shared<Cubes>();
  const auto ms = methods();
  for (const auto& in : vector_inputs())
    for (const auto& m : ms) {
      const Outcome o = claim(m.label, in);
      CaseDef d = new_case("vectors", in.label, m.label, vec(in.x, in.y, in.z),
                            m.label);
      d.c.expect = o == Outcome::Accurate ? accurate(m.angle_deg, "deg", outcome_text(o, m))
                   : o == Outcome::Bounded ? robust(outcome_text(o, m), "deg")
                                           : documented(outcome_text(o, m));
      d.measure = [cubes, m, o, in] { return measure_vector(m.label, m, o, in, *cubes); };
      cat.push_back(std::move(d));
    }
}

void add_cube_cases(Catalogue& cat) {
  auto ids = std::make_shared<tex::TextureCube>(face_id_cube());
  auto cubes = std::make_shared<Cubes>();
  for (const auto& in : tie_inputs()) {
    const int want = documented_face(in.x, in.y, in.z);
    const std::string text = std::string("face ") + kFaceNames[want] + " (documented tie rule z, y, x)";
    // 1. tex::cube_face_coord, the function the sampler documents.
    {
      CaseDef d = new_case("cube", in.label, "cube_face_coord", vec(in.x, in.y, in.z),
                            "cube_face_coord");
      d.c.expect = accurate(0, "face", text + ", s and t finite in [0, 1]");
      d.measure = [in, want] {
        const tex::CubeCoord cc = tex::cube_face_coord(in.x, in.y, in.z);
        Measurement m;
        m.result = std::string(kFaceNames[cc.face % 6]) + " s=" + num(cc.s) + " t=" + num(cc.t);
        m.finite = std::isfinite(cc.s) && std::isfinite(cc.t);
        m.error = cc.face == want ? 0.0 : 1.0;
        m.holds = cc.s >= 0 && cc.s <= 1 && cc.t >= 0 && cc.t <= 1;
        return m;
      };
      cat.push_back(std::move(d));
    }
    // 2. The real sampler (fast path on a 16-lane batch and the scalar call) on a face-id cube.
    {
      CaseDef d = new_case("cube", in.label, "sampleCube-face-id", vec(in.x, in.y, in.z),
                            "sampleCube (1x1 face-id cube, nearest; n = 1 and n = 16)");
      d.c.expect = accurate(0, "face", text + " in both calls");
      d.measure = [in, want, ids] {
        tex::SamplerCube s;
        s.texture = ids.get();
        s.state.min_filter = s.state.mag_filter = tex::Filter::Nearest;
        float x[16], y[16], z[16], out[64];
        for (int i = 0; i < 16; ++i) x[i] = in.x, y[i] = in.y, z[i] = in.z;
        tex::sampleCube(s, x, y, z, 16, out);
        float one[4];
        tex::sampleCube(s, &in.x, &in.y, &in.z, 1, one);
        const int f16 = static_cast<int>(std::lround(out[0] * 255.0f / 40.0f));
        const int f1 = static_cast<int>(std::lround(one[0] * 255.0f / 40.0f));
        Measurement m;
        m.finite = std::isfinite(out[0]) && std::isfinite(one[0]);
        m.result = std::string(f1 >= 0 && f1 < 6 ? kFaceNames[f1] : "?") + " / " +
                   (f16 >= 0 && f16 < 6 ? kFaceNames[f16] : "?");
        m.error = (f1 == want ? 0.0 : 1.0) + (f16 == want ? 0.0 : 1.0);
        return m;
      };
      cat.push_back(std::move(d));
    }
  }
}

}  // namespace cgprog::stability
