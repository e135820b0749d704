// C8_5f_bumpSurfShadowRamp — geometric self-shadowing (The Cg Tutorial §8.5.3) applied to C8E2f with
// the steep ramp instead of the step (spec §5; NVIDIA's fp1.0 diffuse-bump sample uses the same x8):
//
//   S = saturate(8 * light.z);                 // 0 below the horizon, 1 above light.z = 1/8
//   diffuse = max(dot(normal, light), 0);
//   color = S * diffuse;
//
// Same inputs and uniforms as C8E2f. Records (--dump): "light", "normal", "diffuse", "S".
#pragma once

#include <array>
#include <string_view>
#include <tuple>

#include "programs/C8E2f_bumpSurf.h"

namespace cgprog {

struct C8_5f_bumpSurfShadowRamp {
  static constexpr const char* kName = "C8_5f_bumpSurfShadowRamp";
  static constexpr std::array<std::string_view, 4> kRecorded{"light", "normal", "diffuse", "S"};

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
    L S = cg::saturate(L(8.0f) * light.z);
    L diffuse = cg::max(dot(normal, light), L(0.0f));
    ctx.record("light", light);
    ctx.record("normal", normal);
    ctx.record("diffuse", diffuse);
    ctx.record("S", S);
    return float4(S * diffuse);
  }
};

}  // namespace cgprog
