// The Chapter 8 programs at single points, with numbers from spec §6 (derived by hand there).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "programs/C8E1v_bumpWall.h"
#include "programs/C8E2f_bumpSurf.h"
#include "programs/C8E3v_specWall.h"
#include "programs/C8E4f_specSurf.h"
#include "programs/C8E5v_bumpAny.h"
#include "programs/C8E6v_torus.h"
#include "programs/C8_5f_specSurfShadowRamp.h"
#include "programs/C8_5f_specSurfShadowStep.h"
#include "programs/camera.h"
#include "programs/geometry.h"
#include "textures/texture.h"

using namespace cgprog;

namespace {

/// A program context that keeps lane 0 of every recorded value.
struct RecordCtx {
  std::map<std::string, std::vector<float>> values;
  template <class V>
  void record(const char* name, const V& v) {
    std::vector<float>& out = values[name];
    out.clear();
    if constexpr (requires { V::components; }) {
      for (int i = 0; i < V::components; ++i) out.push_back(cg::lane(v[i], 0));
    } else {
      out.push_back(cg::lane(v, 0));
    }
  }
};

cg::float3_t<float> F3(float x, float y, float z) { return {x, y, z}; }

/// A 4x4 texture of one texel, no mipmaps (any filter gives that texel).
tex::Texture2D flat_texture(tex::Format f, std::vector<float> texel) {
  std::vector<float> v;
  for (int i = 0; i < 16; ++i) v.insert(v.end(), texel.begin(), texel.end());
  return tex::Texture2D::from_floats(f, 4, 4, v);
}

const vec3 kWallLight{-9.4600f, -8.1705f, 4.0f};

cg::float4x4_t<float> torus_mvp() {
  Scene s = builtin_scene("torus");
  return model_view_projection(s);
}

}  // namespace

TEST(Cg, ExpandIsTheBooksFormula) {
  auto n = cg::expand(F3(128.0f / 255.0f, 0.0f, 1.0f));
  EXPECT_NEAR(n.x, 0.00392, 1e-5);  // byte 128 expands to +0.00392, not 0
  EXPECT_FLOAT_EQ(n.y, -1.0f);
  EXPECT_FLOAT_EQ(n.z, 1.0f);
}

TEST(Cg, MinMaxAndSaturateOnSimdLanesMatchOneFloat) {
  // min, max and saturate on 16 SIMD lanes (with AVX-512 one vminps / vmaxps each) against the
  // float forms, bit for bit, on every pair of special values: NaN either side, -0 against +0,
  // infinities, and equal values.
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const float v[] = {nan, -0.0f, 0.0f, 1.0f, -1.0f, 0.5f, 2.0f, inf, -inf, 1e-40f, 3.0f};
  constexpr int n = sizeof(v) / sizeof(float);
  using L = cg::SimdLanes<16>;
  const auto bits = [](float x) { return std::bit_cast<uint32_t>(x); };
  int checked = 0;
  for (int i0 = 0; i0 < n * n; i0 += 16) {
    float a[16], b[16];
    for (int l = 0; l < 16; ++l) a[l] = v[((i0 + l) / n) % n], b[l] = v[(i0 + l) % n];
    const L la = L::load(a), lb = L::load(b);
    const L mn = cg::min(la, lb), mx = cg::max(la, lb), sa = cg::saturate(la);
    for (int l = 0; l < 16; ++l) {
      EXPECT_EQ(bits(mn[l]), bits(cg::min(a[l], b[l]))) << a[l] << " " << b[l];
      EXPECT_EQ(bits(mx[l]), bits(cg::max(a[l], b[l]))) << a[l] << " " << b[l];
      EXPECT_EQ(bits(sa[l]), bits(cg::saturate(a[l]))) << a[l];
      ++checked;
    }
  }
  EXPECT_GE(checked, n * n);
  EXPECT_EQ(bits(cg::saturate(nan)), bits(0.0f));  // Cg's saturate maps NaN to 0
}

TEST(VertexPrograms, WallLightDirectionAtTheCentre) {  // spec §6.4
  C8E1v_bumpWall::Uniforms u;
  u.lightPosition = F3(kWallLight[0], kWallLight[1], kWallLight[2]);
  u.modelViewProj = model_view_projection(builtin_scene("wall"));
  auto out = C8E1v_bumpWall::main<float>({{0, 0, 0, 1}, {0.5f, 0.5f}}, u);
  auto l = cg::normalize(out.lightDirection);
  EXPECT_NEAR(l.x, -0.7208, 1e-4);
  EXPECT_NEAR(l.y, -0.6225, 1e-4);
  EXPECT_NEAR(l.z, 0.3048, 1e-4);
  EXPECT_FLOAT_EQ(out.oTexCoord.x, 0.5f);
}

TEST(VertexPrograms, WallSpansTheSpecsWindowRange) {  // spec §6.4: x ≈ 108.8 … 291.2
  auto mvp = model_view_projection(builtin_scene("wall"));
  for (float x : {-7.0f, 7.0f}) {
    auto c = cg::mul(mvp, cg::float4_t<float>{x, 0, 0, 1});
    float wx = (c.x / c.w + 1.0f) * 200.0f;
    EXPECT_NEAR(wx, x < 0 ? 108.8 : 291.2, 0.1);
  }
}

TEST(VertexPrograms, TorusAtParametricOrigin) {  // spec §6.6 (s,t) = (0,0)
  C8E6v_torus::Uniforms u;
  u.lightPosition = F3(-8, 0, 15);
  u.eyePosition = F3(0, 0, 18);
  u.modelViewProj = torus_mvp();
  auto o = C8E6v_torus::main<float>({{0, 0}}, u);
  EXPECT_NEAR(o.lightDirection.x, 0, 1e-4);
  EXPECT_NEAR(o.lightDirection.y, 15, 1e-4);
  EXPECT_NEAR(o.lightDirection.z, -16, 1e-4);
  // halfAngle from E_tex = (0, 18, -8): normalize(L̂ + Ê)
  auto h = cg::normalize(cg::normalize(F3(0, 15, -16)) + cg::normalize(F3(0, 18, -8)));
  EXPECT_NEAR(o.halfAngle.y, h.y, 1e-5);
  EXPECT_NEAR(o.halfAngle.z, h.z, 1e-5);
  EXPECT_FLOAT_EQ(o.oTexCoord.x, 0.0f);
}

TEST(VertexPrograms, TorusTopOfTheTube) {  // spec §6.6 (s,t) = (0, 0.25)
  C8E6v_torus::Uniforms u;
  u.lightPosition = F3(-8, 0, 15);
  u.eyePosition = F3(0, 0, 18);
  u.modelViewProj = torus_mvp();
  auto o = C8E6v_torus::main<float>({{0, 0.25f}}, u);
  EXPECT_NEAR(o.lightDirection.x, 0, 1e-4);
  EXPECT_NEAR(o.lightDirection.y, 14, 1e-4);
  EXPECT_NEAR(o.lightDirection.z, 13, 1e-4);
  EXPECT_NEAR(o.halfAngle.x, 0, 1e-4);
  EXPECT_NEAR(o.halfAngle.y, 0.5569, 1e-4);
  EXPECT_NEAR(o.halfAngle.z, 0.8306, 1e-4);
  EXPECT_FLOAT_EQ(o.oTexCoord.x, 0.0f);
  EXPECT_FLOAT_EQ(o.oTexCoord.y, 0.5f);
  // P = (6, 0, 2) projects to window ≈ (330, 200)
  float wx = (o.position.x / o.position.w + 1.0f) * 200.0f, wy = (o.position.y / o.position.w + 1.0f) * 200.0f;
  EXPECT_NEAR(wx, 330.0, 0.5);
  EXPECT_NEAR(wy, 200.0, 0.5);
  // E_tex = (0, 6, 16): recover it from halfAngle's construction with the eye moved onto the light
  u.lightPosition = u.eyePosition;
  auto e = C8E6v_torus::main<float>({{0, 0.25f}}, u);
  EXPECT_NEAR(e.lightDirection.y, 6, 1e-4);
  EXPECT_NEAR(e.lightDirection.z, 16, 1e-4);
}

TEST(VertexPrograms, TorusOuterSilhouettePoint) {  // spec §6.6: (8,0,0) at window x ≈ 354
  C8E6v_torus::Uniforms u;
  u.modelViewProj = torus_mvp();
  auto o = C8E6v_torus::main<float>({{0, 0}}, u);
  EXPECT_NEAR((o.position.x / o.position.w + 1.0f) * 200.0f, 354.0, 0.5);
}

TEST(VertexPrograms, BumpAnyUsesNCrossTOnEveryFloorFace) {
  Mesh room = make_room();
  const vec3 light{0, 0, 0};
  for (size_t f = 0; f < 6; ++f) {
    size_t v0 = f * 4;
    C8E5v_bumpAny::Input<float> in;
    in.position = F3(room.positions[v0][0], room.positions[v0][1], room.positions[v0][2]);
    in.normal = F3(room.normals[v0][0], room.normals[v0][1], room.normals[v0][2]);
    in.tangent = F3(room.tangents[v0][0], room.tangents[v0][1], room.tangents[v0][2]);
    in.texCoord = {room.texcoords[v0][0], room.texcoords[v0][1]};
    C8E5v_bumpAny::Uniforms u;
    u.lightPosition = F3(light[0], light[1], light[2]);
    u.modelViewProj = model_view_projection(builtin_scene("floor"));
    auto o = C8E5v_bumpAny::main<float>(in, u);
    // By hand: B = N x T must point along increasing t on the face (spec §2.3).
    // Find the face's direction of increasing t from two of its vertices with different t.
    cg::float3_t<float> dPdt{0, 0, 0};
    for (size_t k = 1; k < 4; ++k)
      if (room.texcoords[v0 + k][0] == room.texcoords[v0][0] && room.texcoords[v0 + k][1] != room.texcoords[v0][1]) {
        float dt = room.texcoords[v0 + k][1] - room.texcoords[v0][1];
        for (int c = 0; c < 3; ++c) dPdt[c] = (room.positions[v0 + k][c] - room.positions[v0][c]) / dt;
      }
    auto B = cg::cross(in.normal, in.tangent);
    EXPECT_GT(cg::dot(B, dPdt), 13.9f) << "face " << f;  // |dP/dt| = 14, B unit: parallel
    auto L = F3(0, 0, 0) - in.position;
    EXPECT_NEAR(o.lightDirection.x, cg::dot(in.tangent, L), 1e-5) << "face " << f;
    EXPECT_NEAR(o.lightDirection.y, cg::dot(B, L), 1e-5) << "face " << f;
    EXPECT_NEAR(o.lightDirection.z, cg::dot(in.normal, L), 1e-5) << "face " << f;
  }
  // floor vertex (-7,-7,14), light at the origin: L = (7, 7, -14), T = x, B = N x T = -z, N = y
  C8E5v_bumpAny::Uniforms u;
  u.modelViewProj = model_view_projection(builtin_scene("floor"));
  auto o = C8E5v_bumpAny::main<float>({F3(-7, -7, 14), F3(0, 1, 0), F3(1, 0, 0), {0, 0}}, u);
  EXPECT_FLOAT_EQ(o.lightDirection.x, 7);
  EXPECT_FLOAT_EQ(o.lightDirection.y, 14);
  EXPECT_FLOAT_EQ(o.lightDirection.z, 7);
}

// ---- fragment programs ----------------------------------------------------------------------
class FragmentPrograms : public ::testing::Test {
 protected:
  // n = (0, 0, 1) exactly (float texel 0.5, 0.5, 1): the spec's "exact math" numbers
  tex::Texture2D exact_ = flat_texture(tex::Format::RGB32F, {0.5f, 0.5f, 1.0f});
  // the Toolkit's flat byte texel (128, 128, 254)
  tex::Texture2D bytes_ = tex::Texture2D(tex::Format::RGB8, 1, 1, {128, 128, 254});
  tex::SamplerCube math_{};
  void SetUp() override { math_.method = tex::NormalizeMethod::Math; }
  tex::Sampler2D sampler(const tex::Texture2D& t) {
    tex::Sampler2D s;
    s.texture = &t;
    s.state.min_filter = tex::Filter::Linear;
    return s;
  }
};

TEST_F(FragmentPrograms, BumpSurfExactMathAtWallCentre) {  // spec §6.4/6.5: diffuse 0.3048
  C8E2f_bumpSurf::Uniforms u{sampler(exact_), math_};
  RecordCtx ctx;
  auto c = C8E2f_bumpSurf::main<float>({{0.5f, 0.5f}, F3(kWallLight[0], kWallLight[1], kWallLight[2])}, u, ctx);
  EXPECT_NEAR(c.x, 0.3048, 2e-4);
  EXPECT_EQ(c.x, c.w);
  EXPECT_NEAR(ctx.values["light"][0], -0.7208, 1e-4);
  EXPECT_NEAR(ctx.values["normal"][2], 1.0, 1e-6);
}

TEST_F(FragmentPrograms, BumpSurfWithTheByteTexel) {
  // by hand: n = expand(128,128,254) = (0.003922, 0.003922, 0.992157);
  // n·L̂ = 0.003922·(−0.7208 − 0.6225) + 0.992157·0.3048 = 0.29714
  C8E2f_bumpSurf::Uniforms u{sampler(bytes_), math_};
  RecordCtx ctx;
  auto c = C8E2f_bumpSurf::main<float>({{0.5f, 0.5f}, F3(kWallLight[0], kWallLight[1], kWallLight[2])}, u, ctx);
  EXPECT_NEAR(c.x, 0.29714, 2e-4);
}

TEST_F(FragmentPrograms, SpecSurfExactMathAtSpecularWallCentre) {  // spec §6.5
  C8E3v_specWall::Uniforms vu;
  vu.lightPosition = F3(kWallLight[0], kWallLight[1], kWallLight[2]);
  vu.eyePosition = F3(0, 0, 20);
  auto v = C8E3v_specWall::main<float>({{0, 0, 0, 1}, {0.5f, 0.5f}}, vu);
  EXPECT_NEAR(v.halfAngle.x, -0.4462, 1e-4);
  EXPECT_NEAR(v.halfAngle.y, -0.3854, 1e-4);
  EXPECT_NEAR(v.halfAngle.z, 0.8077, 1e-4);
  C8E4f_specSurf::Uniforms u;
  u.ambient = 0.2f;
  u.LMd = {0.8f, 0.7f, 0.2f, 0.0f};
  u.LMs = {0.5f, 0.5f, 0.8f, 0.0f};
  u.normalMap = sampler(exact_);
  u.normalizeCube = u.normalizeCube2 = math_;
  RecordCtx ctx;
  auto c = C8E4f_specSurf::main<float>({v.oTexCoord, v.lightDirection, v.halfAngle}, u, ctx);
  EXPECT_NEAR(ctx.values["diffuse"][0], 0.3048, 2e-4);
  EXPECT_NEAR(ctx.values["specular8"][0], 0.1811, 2e-4);
  EXPECT_NEAR(c.x, 0.494, 1e-3);
  EXPECT_NEAR(c.y, 0.444, 1e-3);
  EXPECT_NEAR(c.z, 0.246, 1e-3);
  EXPECT_FLOAT_EQ(c.w, 0.0f);  // LMd.w = LMs.w = 0
}

TEST_F(FragmentPrograms, SpecSurfExactMathAtTorusTop) {  // spec §6.6: diffuse 0.6805, spec8 0.2266
  C8E4f_specSurf::Uniforms u;
  u.ambient = 0.3f;
  u.LMd = {0.9f, 0.6f, 0.3f, 1.0f};
  u.LMs = {1, 1, 1, 1};
  u.normalMap = sampler(exact_);
  u.normalizeCube = u.normalizeCube2 = math_;
  RecordCtx ctx;
  auto c = C8E4f_specSurf::main<float>({{0, 0.5f}, F3(0, 14, 13), F3(0, 0.5569f, 0.8306f)}, u, ctx);
  EXPECT_NEAR(ctx.values["diffuse"][0], 0.6805, 2e-4);
  EXPECT_NEAR(ctx.values["specular8"][0], 0.2266, 5e-4);
  // by hand: LMd·(0.3 + 0.6805) + LMs·0.2266 (x > 1 until the framebuffer clamp)
  EXPECT_NEAR(c.x, 0.9 * 0.9805 + 0.2266, 1e-3);
  EXPECT_NEAR(c.y, 0.6 * 0.9805 + 0.2266, 1e-3);
  EXPECT_NEAR(c.z, 0.3 * 0.9805 + 0.2266, 1e-3);
}

TEST_F(FragmentPrograms, SelfShadowingFormsBelowAndAboveTheHorizon) {
  C8E4f_specSurf::Uniforms u;
  u.ambient = 0.3f;
  u.LMd = {0.9f, 0.6f, 0.3f, 1.0f};
  u.LMs = {1, 1, 1, 1};
  u.normalMap = sampler(exact_);
  u.normalizeCube = u.normalizeCube2 = math_;
  RecordCtx ctx;
  // light below the horizon (z < 0), normal (0,0,1): both forms give ambient only
  auto below = C8_5f_specSurfShadowStep::main<float>({{0, 0}, F3(1, 0, -0.1f), F3(0, 0, 1)}, u, ctx);
  EXPECT_FLOAT_EQ(below.x, 0.9f * 0.3f);
  auto below_r = C8_5f_specSurfShadowRamp::main<float>({{0, 0}, F3(1, 0, -0.1f), F3(0, 0, 1)}, u, ctx);
  EXPECT_FLOAT_EQ(below_r.x, 0.9f * 0.3f);
  // light at z = 1/16 of its length: ramp S = 0.5 (by hand: saturate(8 · 0.0625))
  float lz = 0.0625f, lx = std::sqrt(1.0f - lz * lz);
  C8_5f_specSurfShadowRamp::main<float>({{0, 0}, F3(lx, 0, lz), F3(0, 0, 1)}, u, ctx);
  EXPECT_NEAR(ctx.values["S"][0], 0.5, 1e-5);
  // straight above: no shadowing, same as C8E4f
  auto step = C8_5f_specSurfShadowStep::main<float>({{0, 0}, F3(0, 0, 1), F3(0, 0, 1)}, u, ctx);
  auto plain = C8E4f_specSurf::main<float>({{0, 0}, F3(0, 0, 1), F3(0, 0, 1)}, u, ctx);
  EXPECT_FLOAT_EQ(step.x, plain.x);
  EXPECT_FLOAT_EQ(step.x, 0.9f * 1.3f + 1.0f);
}

template <class L>
void expect_lanes_match_float(const C8E4f_specSurf::Uniforms& u) {
  RecordCtx ctx;
  auto ref = C8E4f_specSurf::main<float>({{0, 0.5f}, F3(0, 14, 13), F3(0, 0.5569f, 0.8306f)}, u, ctx);
  C8E4f_specSurf::Input<L> in;
  in.normalMapTexCoord = {L(0.0f), L(0.5f)};
  in.lightDirection = cg::float3_t<L>(F3(0, 14, 13));
  in.halfAngle = cg::float3_t<L>(F3(0, 0.5569f, 0.8306f));
  auto c = C8E4f_specSurf::main<L>(in, u, ctx);
  for (int i = 0; i < cg::lanes_v<L>; ++i) {
    EXPECT_EQ(cg::lane(c.x, i), ref.x) << i;
    EXPECT_EQ(cg::lane(c.y, i), ref.y) << i;
    EXPECT_EQ(cg::lane(c.z, i), ref.z) << i;
  }
}

TEST_F(FragmentPrograms, LanesGiveTheSameBitsAsOneFloat) {
  C8E4f_specSurf::Uniforms u;
  u.ambient = 0.3f;
  u.LMd = {0.9f, 0.6f, 0.3f, 1.0f};
  u.LMs = {1, 1, 1, 1};
  u.normalMap = sampler(bytes_);
  u.normalizeCube = u.normalizeCube2 = math_;
  expect_lanes_match_float<cg::ScalarLanes<4>>(u);
  expect_lanes_match_float<cg::ScalarLanes<cg::kNativeLanes>>(u);
  expect_lanes_match_float<cg::SimdLanes<4>>(u);
  expect_lanes_match_float<cg::SimdLanes<cg::kNativeLanes>>(u);
}

TEST(Matrices, GluPerspectiveAndLookAt) {
  // gluPerspective(90, 1, 1, 3): cot(45°) = 1; m22 = -(3+1)/2 = -2; m23 = -2·1·3/2 = -3
  auto p = glu_perspective(90.0, 1.0, 1.0, 3.0);
  EXPECT_NEAR(p.row[0][0], 1.0f, 1e-6);
  EXPECT_NEAR(p.row[1][1], 1.0f, 1e-6);
  EXPECT_FLOAT_EQ(p.row[2][2], -2.0f);
  EXPECT_FLOAT_EQ(p.row[2][3], -3.0f);
  EXPECT_FLOAT_EQ(p.row[3][2], -1.0f);
  EXPECT_FLOAT_EQ(p.row[3][3], 0.0f);
  // gluLookAt from (0,0,20) at the origin: identity rotation, translation -20 in z
  auto v = glu_look_at({0, 0, 20}, {0, 0, 0}, {0, 1, 0});
  EXPECT_FLOAT_EQ(v.row[0][0], 1.0f);
  EXPECT_FLOAT_EQ(v.row[1][1], 1.0f);
  EXPECT_FLOAT_EQ(v.row[2][2], 1.0f);
  EXPECT_FLOAT_EQ(v.row[2][3], -20.0f);
  // from +x looking at the origin: view z axis = +x, so world (1,0,0) maps to view z = -(distance-1)
  auto w = glu_look_at({5, 0, 0}, {0, 0, 0}, {0, 1, 0});
  auto q = cg::mul(w, cg::float4_t<float>{1, 0, 0, 1});
  EXPECT_NEAR(q.z, -4.0f, 1e-6);
  EXPECT_NEAR(q.x, 0.0f, 1e-6);
}
