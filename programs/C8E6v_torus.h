// C8E6v_torus — The Cg Tutorial, Example 8-6 (p. 223): roll a flat (s, t) patch into a torus and
// build its texture-space frame analytically.
//
//   void C8E6v_torus(float2 parametric : POSITION,
//                out float4 position       : POSITION,
//                out float2 oTexCoord      : TEXCOORD0,
//                out float3 lightDirection : TEXCOORD1,
//                out float3 halfAngle      : TEXCOORD2,
//            uniform float3   lightPosition,  // object space
//            uniform float3   eyePosition,    // object space
//            uniform float4x4 modelViewProj,
//            uniform float2   torusInfo)      // (M, N) = (ring radius, tube radius)
//
// Fidelity note (spec §1): oTexCoord = (-6 s, 2 t), so u decreases along +T and the map's red axis
// points against T; the horizontal relief is lit mirror-wise, as in the original.
#pragma once

#include <tuple>

#include "programs/cg.h"

namespace cgprog {

struct C8E6v_torus {
  static constexpr const char* kName = "C8E6v_torus";

  struct Uniforms {
    cg::float3_t<float> lightPosition{0, 0, 0};  ///< object space
    cg::float3_t<float> eyePosition{0, 0, 0};    ///< object space
    cg::float4x4_t<float> modelViewProj{};
    cg::float2_t<float> torusInfo{6.0f, 2.0f};   ///< (M, N)
  };

  template <class L>
  struct Input {
    cg::float2_t<L> parametric;  // : POSITION
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::parametric, cg::Semantic::POSITION, "parametric")};
    }
  };

  template <class L>
  struct Output {
    cg::float4_t<L> position;        // : POSITION
    cg::float2_t<L> oTexCoord;       // : TEXCOORD0
    cg::float3_t<L> lightDirection;  // : TEXCOORD1
    cg::float3_t<L> halfAngle;       // : TEXCOORD2
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Output::position, cg::Semantic::POSITION, "position"),
                        cg::bind(&Output::oTexCoord, cg::Semantic::TEXCOORD0, "oTexCoord"),
                        cg::bind(&Output::lightDirection, cg::Semantic::TEXCOORD1, "lightDirection"),
                        cg::bind(&Output::halfAngle, cg::Semantic::TEXCOORD2, "halfAngle")};
    }
  };

  template <class L>
  static Output<L> main(const Input<L>& in, const Uniforms& u) {
    CG_TYPES(L);
    Output<L> out;
    const float pi2 = 6.28318530f;
    // Stretch texture coordinates counterclockwise over the torus to repeat the normal map 6 by 2
    L M = u.torusInfo[0];
    L N = u.torusInfo[1];
    out.oTexCoord = in.parametric * float2(L(-6.0f), L(2.0f));
    // Compute the torus position from its parametric equation
    L cosS, sinS;
    cg::sincos(L(pi2) * in.parametric.x, sinS, cosS);
    L cosT, sinT;
    cg::sincos(L(pi2) * in.parametric.y, sinT, cosT);
    float3 torusPosition = float3((M + N * cosT) * cosS, (M + N * cosT) * sinS, N * sinT);
    out.position = mul(u.modelViewProj, float4(torusPosition, L(1.0f)));
    // Compute the per-vertex rotation matrix
    float3 dPds = float3(-sinS * (M + N * cosT), cosS * (M + N * cosT), L(0.0f));
    float3 norm_dPds = normalize(dPds);
    float3 normal = float3(cosS * cosT, sinS * cosT, sinT);
    float3 dPdt = cross(normal, norm_dPds);
    float3x3 rotation = float3x3(norm_dPds, dPdt, normal);
    // Rotate the object-space vectors to texture space
    float3 eyeDirection = float3(u.eyePosition) - torusPosition;
    out.lightDirection = float3(u.lightPosition) - torusPosition;
    out.lightDirection = mul(rotation, out.lightDirection);
    eyeDirection = mul(rotation, eyeDirection);
    out.halfAngle = normalize(normalize(out.lightDirection) + normalize(eyeDirection));
    return out;
  }
};

}  // namespace cgprog
