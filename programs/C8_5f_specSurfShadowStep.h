// C8_5f_specSurfShadowStep — geometric self-shadowing (The Cg Tutorial §8.5.3) applied to C8E4f,
// in the book's step form:
//
//   diffuse  = light.z > 0 ? max(dot(normal, light), 0) : 0;
//   specular = dot(normal, light) > 0 && light.z > 0 ? max(dot(normal, halfAngle), 0) : 0;
//   color    = LMd * (ambient + diffuse) + LMs * specular^8;     // ambient is not shadowed
//
// max, as the book writes it, where C8E4f has saturate (they differ only for dot products above 1,
// which a quantized normal and cube map can give by < 1%). Same inputs and uniforms as C8E4f.
// Records (--dump): "normal", "light", "halfAngle", "diffuse", "specular".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/C8E4f_specSurf.h"

namespace cgprog {

struct C8_5f_specSurfShadowStep {
  static constexpr const char* kName = "C8_5f_specSurfShadowStep";
  static constexpr std::array<std::string_view, 5> kRecorded{"normal", "light", "halfAngle", "diffuse",
                                                             "specular"};

  using Uniforms = C8E4f_specSurf::Uniforms;
  template <class L> using Input = C8E4f_specSurf::Input<L>;
  // Its quad neighbours are C8E4f_specSurf's: tex2D's level of detail at normalMapTexCoord (pipeline/raster.h).
  static constexpr std::string_view kLodInput = C8E4f_specSurf::kLodInput;
  static bool pixel_lanes(const Uniforms& u) { return C8E4f_specSurf::pixel_lanes(u); }

  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    float3 normal = cg::expand(cg::tex2D(u.normalMap, in.normalMapTexCoord).xyz());
    float3 light = cg::expand(cg::texCUBE(u.normalizeCube, in.lightDirection).xyz());
    float3 halfAngle = cg::expand(cg::texCUBE(u.normalizeCube2, in.halfAngle).xyz());
    L diffuse = cg::select(light.z > L(0.0f), cg::max(dot(normal, light), L(0.0f)), L(0.0f));
    L specular = cg::select(dot(normal, light) > L(0.0f) && light.z > L(0.0f),
                            cg::max(dot(normal, halfAngle), L(0.0f)), L(0.0f));
    L specular2 = specular * specular;
    L specular4 = specular2 * specular2;
    L specular8 = specular4 * specular4;
    ctx.record("normal", normal);
    ctx.record("light", light);
    ctx.record("halfAngle", halfAngle);
    ctx.record("diffuse", diffuse);
    ctx.record("specular", specular);
    return float4(u.LMd) * (L(u.ambient) + diffuse) + float4(u.LMs) * specular8;
  }
};

}  // namespace cgprog
