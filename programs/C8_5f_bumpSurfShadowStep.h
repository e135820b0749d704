// C8_5f_bumpSurfShadowStep — The Cg Tutorial §8.5.3 "Geometric self-shadowing" applied to C8E2f
// (diffuse only), in the book's step form:
//
//   diffuse = light.z > 0 ? max(dot(normal, light), 0) : 0;
//
// The ?: enforces self-shadowing for the large-scale (geometric) surface, whose normal is +z in
// texture space; the max for the small-scale (bumped) normal. Same inputs and uniforms as C8E2f.
// Records (--dump): "light", "normal", "diffuse".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/C8E2f_bumpSurf.h"

namespace cgprog {

struct C8_5f_bumpSurfShadowStep {
  static constexpr const char* kName = "C8_5f_bumpSurfShadowStep";
  static constexpr std::array<std::string_view, 3> kRecorded{"light", "normal", "diffuse"};

  using Uniforms = C8E2f_bumpSurf::Uniforms;
  template <class L> using Input = C8E2f_bumpSurf::Input<L>;
  // Its quad neighbours are C8E2f_bumpSurf's: tex2D's level of detail at normalMapTexCoord (pipeline/raster.h).
  static constexpr std::string_view kLodInput = C8E2f_bumpSurf::kLodInput;
  static bool pixel_lanes(const Uniforms& u) { return C8E2f_bumpSurf::pixel_lanes(u); }

  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    float3 light = cg::expand(cg::texCUBE(u.normalizeCube, in.lightDir).xyz());
    float3 normal = cg::expand(cg::tex2D(u.normalMap, in.normalMapTexCoord).xyz());
    L diffuse = cg::select(light.z > L(0.0f), cg::max(dot(normal, light), L(0.0f)), L(0.0f));
    ctx.record("light", light);
    ctx.record("normal", normal);
    ctx.record("diffuse", diffuse);
    return float4(diffuse);
  }
};

}  // namespace cgprog
