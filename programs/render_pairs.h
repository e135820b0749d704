// Internal to programs/render*.cpp: how one (vertex, fragment) program pair is prepared and drawn.
// The registry of compiled pairs is split over several translation units (render_pairs_*.cpp) so
// that the heavy cgp::Pipeline<VP, FP> instantiations compile in parallel.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "programs/C8E1v_bumpWall.h"
#include "programs/C8E2f_bumpSurf.h"
#include "programs/C8E3v_specWall.h"
#include "programs/C8E4f_specSurf.h"
#include "programs/C8E5v_bumpAny.h"
#include "programs/C8E6v_torus.h"
#include "programs/C8_5f_bumpSurfShadowRamp.h"
#include "programs/C8_5f_bumpSurfShadowStep.h"
#include "programs/C8_5f_decalGloss.h"
#include "programs/C8_5f_specSurfShadowRamp.h"
#include "programs/C8_5f_specSurfShadowStep.h"
#include "programs/fixed_function.h"
#include "programs/geometry.h"
#include "programs/scene.h"

namespace cgprog::detail {

// ---- per-program vertex data and uniforms ---------------------------------------------------
template <class VP>
std::vector<typename VP::template Input<float>> vertices(const Mesh& m) {
  std::vector<typename VP::template Input<float>> out(m.vertex_count());
  for (size_t i = 0; i < out.size(); ++i) {
    auto& v = out[i];
    const vec3& p = m.positions[i];
    if constexpr (std::is_same_v<VP, C8E6v_torus>) {
      v.parametric = {m.parametric[i][0], m.parametric[i][1]};
    } else if constexpr (std::is_same_v<VP, C8E5v_bumpAny>) {
      v.position = {p[0], p[1], p[2]};
      v.normal = {m.normals[i][0], m.normals[i][1], m.normals[i][2]};
      v.tangent = {m.tangents[i][0], m.tangents[i][1], m.tangents[i][2]};
      v.texCoord = {m.texcoords[i][0], m.texcoords[i][1]};
    } else if constexpr (std::is_same_v<VP, FixedFunction_unlitVertex>) {
      v.position = {p[0], p[1], p[2], 1.0f};
    } else {  // C8E1v, C8E3v
      v.position = {p[0], p[1], p[2], 1.0f};
      v.texCoord = {m.texcoords[i][0], m.texcoords[i][1]};
    }
  }
  return out;
}

inline cg::float3_t<float> f3(const vec3& v) { return {v[0], v[1], v[2]}; }
inline cg::float4_t<float> f4(const vec4& v) { return {v[0], v[1], v[2], v[3]}; }

template <class VP>
typename VP::Uniforms vertex_uniforms(const Scene& s, const cg::float4x4_t<float>& mvp) {
  typename VP::Uniforms u{};
  u.lightPosition = f3(s.light_position);
  u.modelViewProj = mvp;
  if constexpr (requires { u.eyePosition; }) u.eyePosition = f3(s.eye_position);
  if constexpr (requires { u.torusInfo; }) u.torusInfo = {s.geometry.ring_radius, s.geometry.tube_radius};
  return u;
}

/// Texture units as the Toolkit binds them: normal map 0, the cube on 1 and 2, the decal on 3.
struct Bound {
  tex::Sampler2D normalMap, decalMap;
  tex::SamplerCube cube1, cube2;
};

template <class FP>
typename FP::Uniforms fragment_uniforms(const Scene& s, const Bound& b) {
  typename FP::Uniforms u{};
  u.normalMap = b.normalMap;
  u.normalizeCube = b.cube1;
  if constexpr (requires { u.normalizeCube2; }) u.normalizeCube2 = b.cube2;
  if constexpr (requires { u.ambient; }) u.ambient = s.ambient;
  if constexpr (requires { u.LMd; }) u.LMd = f4(s.LMd);
  if constexpr (requires { u.LMs; }) u.LMs = f4(s.LMs);
  if constexpr (requires { u.lightColor; }) u.lightColor = f4(s.LMd);
  if constexpr (requires { u.decalMap; }) u.decalMap = b.decalMap;
  return u;
}

template <class FP>
std::vector<std::string> fragment_dump_names() {
  std::vector<std::string> names{"depth"};
  std::apply([&](const auto&... bnd) { (names.emplace_back(bnd.name), ...); },
             FP::template Input<float>::bindings());
  for (auto n : FP::kRecorded)
    if (std::find(names.begin(), names.end(), n) == names.end()) names.emplace_back(n);
  return names;
}

// ---- the registry ---------------------------------------------------------------------------
struct Prepared;
using Drawer = std::function<void(cgp::Framebuffer&, const cgp::DrawOptions&)>;

struct PairEntry {
  const char* vertex;
  const char* fragment;
  Drawer (*prepare)(const Prepared&);
  cgp::Explanation (*explain)(const cgp::RasterState&, const cgp::Framebuffer&, cgp::LaneMode);
  std::vector<std::string> (*dump_names)();
  int cube_samplers;  ///< samplerCUBE uniforms the fragment program reads (normalizeCube, normalizeCube2)
  bool decal;         ///< the fragment program samples a decal map
};

struct Prepared {
  Scene scene;
  RenderOptions options;
  Mesh mesh;
  tex::Texture2D normal_map;
  std::optional<tex::Texture2D> decal;
  std::optional<tex::TextureCube> cube;
  Bound bound;
  cgp::RasterState state;
  cg::float4x4_t<float> mvp{};
  const PairEntry* pair = nullptr;
  Drawer draw;
  Drawer draw_marker;
  std::unique_ptr<cgp::ThreadPool> pool;
};

template <class VP, class FP>
Drawer prepare_pair(const Prepared& p) {
  auto verts = vertices<VP>(p.mesh);
  auto vu = vertex_uniforms<VP>(p.scene, p.mvp);
  auto fu = fragment_uniforms<FP>(p.scene, p.bound);
  const std::vector<uint32_t>* idx = &p.mesh.indices;
  const cgp::RasterState* st = &p.state;
  return [verts = std::move(verts), vu, fu, idx, st](cgp::Framebuffer& fb, const cgp::DrawOptions& o) {
    cgp::Pipeline<VP, FP>::draw(fb, *st, verts, *idx, vu, fu, o);
  };
}

template <class VP, class FP>
PairEntry entry() {
  return {VP::kName, FP::kName, &prepare_pair<VP, FP>,
          [](const cgp::RasterState& s, const cgp::Framebuffer& fb, cgp::LaneMode l) {
            return cgp::Pipeline<VP, FP>::explain(s, fb, l);
          },
          &fragment_dump_names<FP>,
          requires(typename FP::Uniforms u) { u.normalizeCube2; } ? 2 : 1,
          requires(typename FP::Uniforms u) { u.decalMap; }};
}

/// The pairs of each registry part, in `cgpipe scenes` order.
std::vector<PairEntry> toolkit_pairs();     // render_pairs_toolkit.cpp: 21–24
std::vector<PairEntry> section85_pairs();   // render_pairs_85.cpp: decal/gloss, self-shadowing
std::vector<PairEntry> other_pairs();       // render_pairs_other.cpp: other valid combinations
std::vector<PairEntry> other_pairs_b();     // render_pairs_other2.cpp: the rest of them

}  // namespace cgprog::detail
