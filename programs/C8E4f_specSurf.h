// C8E4f_specSurf — The Cg Tutorial, Example 8-4 (p. 209): diffuse + specular bump mapping; the light
// and half-angle vectors are normalized by the cube map (both samplers bound to the same texture).
//
//   void C8E4f_specSurf(float2 normalMapTexCoord : TEXCOORD0,
//                       float3 lightDirection    : TEXCOORD1,
//                       float3 halfAngle         : TEXCOORD2,
//                   out float4 color : COLOR,
//               uniform float       ambient,
//               uniform float4      LMd,  // Light-material diffuse
//               uniform float4      LMs,  // Light-material specular
//               uniform sampler2D   normalMap,
//               uniform samplerCUBE normalizeCube,
//               uniform samplerCUBE normalizeCube2)
//
// Records (--dump): "normal", "normLightDir", "normHalfAngle", "diffuse", "specular", "specular8".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/cg.h"

namespace cgprog {

struct C8E4f_specSurf {
  static constexpr const char* kName = "C8E4f_specSurf";
  static constexpr std::array<std::string_view, 6> kRecorded{"normal",  "normLightDir", "normHalfAngle",
                                                             "diffuse", "specular",     "specular8"};

  struct Uniforms {
    float ambient = 0.0f;
    cg::float4_t<float> LMd{0, 0, 0, 0};  ///< light colour x diffuse material
    cg::float4_t<float> LMs{0, 0, 0, 0};  ///< light colour x specular material
    cg::sampler2D normalMap{};
    cg::samplerCUBE normalizeCube{};
    cg::samplerCUBE normalizeCube2{};
  };

  /// The only quad neighbours this program reads are those of tex2D's level of detail at
  /// normalMapTexCoord itself; when the cube lookups read none either, the pipeline may shade
  /// single pixels instead of whole quads (pipeline/raster.h, cg::PixelLanes).
  static constexpr std::string_view kLodInput = "normalMapTexCoord";
  static bool pixel_lanes(const Uniforms& u) {
    return !tex::reads_quad(u.normalizeCube) && !tex::reads_quad(u.normalizeCube2);
  }

  template <class L>
  struct Input {
    cg::float2_t<L> normalMapTexCoord;  // : TEXCOORD0
    cg::float3_t<L> lightDirection;     // : TEXCOORD1
    cg::float3_t<L> halfAngle;          // : TEXCOORD2
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::normalMapTexCoord, cg::Semantic::TEXCOORD0, "normalMapTexCoord"),
                        cg::bind(&Input::lightDirection, cg::Semantic::TEXCOORD1, "lightDirection"),
                        cg::bind(&Input::halfAngle, cg::Semantic::TEXCOORD2, "halfAngle")};
    }
  };

  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    // Fetch and expand range-compressed normal
    float3 normalTex = cg::tex2D(u.normalMap, in.normalMapTexCoord).xyz();
    float3 normal = cg::expand(normalTex);
    // Fetch and expand normalized light vector
    float3 normLightDirTex = cg::texCUBE(u.normalizeCube, in.lightDirection).xyz();
    float3 normLightDir = cg::expand(normLightDirTex);
    // Fetch and expand normalized half-angle vector
    float3 normHalfAngleTex = cg::texCUBE(u.normalizeCube2, in.halfAngle).xyz();
    float3 normHalfAngle = cg::expand(normHalfAngleTex);
    // Compute diffuse and specular lighting dot products
    L diffuse = cg::saturate(dot(normal, normLightDir));
    L specular = cg::saturate(dot(normal, normHalfAngle));
    // Successive multiplies to raise specular to 8th power
    L specular2 = specular * specular;
    L specular4 = specular2 * specular2;
    L specular8 = specular4 * specular4;
    ctx.record("normal", normal);
    ctx.record("normLightDir", normLightDir);
    ctx.record("normHalfAngle", normHalfAngle);
    ctx.record("diffuse", diffuse);
    ctx.record("specular", specular);
    ctx.record("specular8", specular8);
    return float4(u.LMd) * (L(u.ambient) + diffuse) + float4(u.LMs) * specular8;
  }
};

}  // namespace cgprog
