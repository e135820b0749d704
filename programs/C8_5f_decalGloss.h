// C8_5f_decalGloss — The Cg Tutorial §8.5.1–8.5.2: C8E4f with a decal texture for the diffuse
// material and a gloss map in the decal's alpha scaling the specular term:
//
//   float4 decal = tex2D(decalMap, normalMapTexCoord);   // same parameterization as the normal map
//   color = (lightColor * decal.rgb) * (ambient + diffuse) + decal.a * LMs * specular^8;
//
// color.a = lightColor.a * (ambient + diffuse) + decal.a * LMs.a * specular^8 (alpha is not shown).
// In a Scene, lightColor comes from Scene::LMd (the light colour alone: the decal is the material).
// Records (--dump): "normal", "normLightDir", "normHalfAngle", "decal", "diffuse", "specular8".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/C8E4f_specSurf.h"

namespace cgprog {

struct C8_5f_decalGloss {
  static constexpr const char* kName = "C8_5f_decalGloss";
  static constexpr std::array<std::string_view, 6> kRecorded{"normal", "normLightDir", "normHalfAngle",
                                                             "decal",  "diffuse",      "specular8"};

  struct Uniforms {
    float ambient = 0.0f;
    cg::float4_t<float> lightColor{1, 1, 1, 1};
    cg::float4_t<float> LMs{0, 0, 0, 0};  ///< light colour x specular material
    cg::sampler2D normalMap{};
    cg::sampler2D decalMap{};             ///< rgb: diffuse material, a: gloss
    cg::samplerCUBE normalizeCube{};
    cg::samplerCUBE normalizeCube2{};
  };

  template <class L> using Input = C8E4f_specSurf::Input<L>;
  /// The only quad neighbours it reads are those of tex2D's level of detail, both lookups at
  /// normalMapTexCoord itself (pipeline/raster.h, cg::PixelLanes).
  static constexpr std::string_view kLodInput = "normalMapTexCoord";
  static bool pixel_lanes(const Uniforms& u) {
    return !tex::reads_quad(u.normalizeCube) && !tex::reads_quad(u.normalizeCube2);
  }

  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    float3 normal = cg::expand(cg::tex2D(u.normalMap, in.normalMapTexCoord).xyz());
    float3 normLightDir = cg::expand(cg::texCUBE(u.normalizeCube, in.lightDirection).xyz());
    float3 normHalfAngle = cg::expand(cg::texCUBE(u.normalizeCube2, in.halfAngle).xyz());
    float4 decal = cg::tex2D(u.decalMap, in.normalMapTexCoord);
    L diffuse = cg::saturate(dot(normal, normLightDir));
    L specular = cg::saturate(dot(normal, normHalfAngle));
    L specular2 = specular * specular;
    L specular4 = specular2 * specular2;
    L specular8 = specular4 * specular4;
    ctx.record("normal", normal);
    ctx.record("normLightDir", normLightDir);
    ctx.record("normHalfAngle", normHalfAngle);
    ctx.record("decal", decal);
    ctx.record("diffuse", diffuse);
    ctx.record("specular8", specular8);
    float4 lightColor = float4(u.lightColor);
    float4 diffuseColor = float4(lightColor.rgb() * decal.rgb(), lightColor.w);
    return diffuseColor * (L(u.ambient) + diffuse) + float4(u.LMs) * (decal.w * specular8);
  }
};

}  // namespace cgprog
