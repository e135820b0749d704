// C8E2f_bumpSurf — The Cg Tutorial, Example 8-2 (p. 206): diffuse bump mapping with a normalization
// cube map.
//
//   float3 expand(float3 v) { return (v - 0.5) * 2; }  // Expand a range-compressed vector
//
//   void C8E2f_bumpSurf(float2 normalMapTexCoord : TEXCOORD0,
//                       float3 lightDir          : TEXCOORD1,
//                   out float4 color : COLOR,
//               uniform sampler2D   normalMap,
//               uniform samplerCUBE normalizeCube)
//
// No saturate: a negative dot product becomes 0 only at the framebuffer clamp. Neither vector is
// renormalized after filtering. Records (--dump): "light", "normal".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/cg.h"

namespace cgprog {

struct C8E2f_bumpSurf {
  static constexpr const char* kName = "C8E2f_bumpSurf";
  static constexpr std::array<std::string_view, 2> kRecorded{"light", "normal"};

  struct Uniforms {
    cg::sampler2D normalMap{};
    cg::samplerCUBE normalizeCube{};
  };

  /// The only quad neighbours this program reads are those of tex2D's level of detail at
  /// normalMapTexCoord itself; when the cube lookups read none either, the pipeline may shade
  /// single pixels instead of whole quads (pipeline/raster.h, cg::PixelLanes).
  static constexpr std::string_view kLodInput = "normalMapTexCoord";
  static bool pixel_lanes(const Uniforms& u) { return !tex::reads_quad(u.normalizeCube); }

  template <class L>
  struct Input {
    cg::float2_t<L> normalMapTexCoord;  // : TEXCOORD0
    cg::float3_t<L> lightDir;           // : TEXCOORD1
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::normalMapTexCoord, cg::Semantic::TEXCOORD0, "normalMapTexCoord"),
                        cg::bind(&Input::lightDir, cg::Semantic::TEXCOORD1, "lightDir")};
    }
  };

  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    // Normalizes light vector with normalization cube map
    float3 lightTex = cg::texCUBE(u.normalizeCube, in.lightDir).xyz();
    float3 light = cg::expand(lightTex);
    // Sample and expand the normal map texture
    float3 normalTex = cg::tex2D(u.normalMap, in.normalMapTexCoord).xyz();
    float3 normal = cg::expand(normalTex);
    ctx.record("light", light);
    ctx.record("normal", normal);
    // Diffuse lighting
    return float4(dot(normal, light));
  }
};

}  // namespace cgprog
