// C8_5f_specSurfShadowRamp — geometric self-shadowing applied to C8E4f with the steep ramp
// (spec §5): S = saturate(8 * light.z) multiplies the diffuse and specular terms, not ambient:
//
//   color = LMd * (ambient + S * diffuse) + S * LMs * specular^8;
//
// diffuse and specular are saturated as in C8E4f. Same inputs and uniforms as C8E4f.
// Records (--dump): "normal", "normLightDir", "normHalfAngle", "diffuse", "specular", "S".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/C8E4f_specSurf.h"

namespace cgprog {

struct C8_5f_specSurfShadowRamp {
  static constexpr const char* kName = "C8_5f_specSurfShadowRamp";
  static constexpr std::array<std::string_view, 6> kRecorded{"normal",   "normLightDir", "normHalfAngle",
                                                             "diffuse",  "specular",     "S"};

  using Uniforms = C8E4f_specSurf::Uniforms;
  template <class L> using Input = C8E4f_specSurf::Input<L>;
  // Its quad neighbours are C8E4f_specSurf's: tex2D's level of detail at normalMapTexCoord (pipeline/raster.h).
  static constexpr std::string_view kLodInput = C8E4f_specSurf::kLodInput;
  static bool pixel_lanes(const Uniforms& u) { return C8E4f_specSurf::pixel_lanes(u); }

  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    float3 normal = cg::expand(cg::tex2D(u.normalMap, in.normalMapTexCoord).xyz());
    float3 normLightDir = cg::expand(cg::texCUBE(u.normalizeCube, in.lightDirection).xyz());
    float3 normHalfAngle = cg::expand(cg::texCUBE(u.normalizeCube2, in.halfAngle).xyz());
    L diffuse = cg::saturate(dot(normal, normLightDir));
    L specular = cg::saturate(dot(normal, normHalfAngle));
    L specular2 = specular * specular;
    L specular4 = specular2 * specular2;
    L specular8 = specular4 * specular4;
    // Geometric self-shadowing: steep ramp on the texture-space light z
    L S = cg::saturate(L(8.0f) * normLightDir.z);
    ctx.record("normal", normal);
    ctx.record("normLightDir", normLightDir);
    ctx.record("normHalfAngle", normHalfAngle);
    ctx.record("diffuse", diffuse);
    ctx.record("specular", specular);
    ctx.record("S", S);
    return float4(u.LMd) * (L(u.ambient) + S * diffuse) + float4(u.LMs) * (S * specular8);
  }
};

}  // namespace cgprog
