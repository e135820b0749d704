// C8E1v_bumpWall — The Cg Tutorial, Example 8-1 (p. 205): vertex program for the bump-mapped wall.
// The wall lies in z = 0 facing +z, so object space is texture space and no rotation is needed.
//
//   void C8E1v_bumpWall(float4 position : POSITION,
//                       float2 texCoord : TEXCOORD0,
//                   out float4 oPosition      : POSITION,
//                   out float2 oTexCoord      : TEXCOORD0,
//                   out float3 lightDirection : TEXCOORD1,
//               uniform float3   lightPosition,  // object space
//               uniform float4x4 modelViewProj)
#pragma once

#include <tuple>

#include "programs/cg.h"

namespace cgprog {

struct C8E1v_bumpWall {
  static constexpr const char* kName = "C8E1v_bumpWall";

  struct Uniforms {
    cg::float3_t<float> lightPosition{0, 0, 0};  ///< object space
    cg::float4x4_t<float> modelViewProj{};
  };

  template <class L>
  struct Input {
    cg::float4_t<L> position;  // : POSITION
    cg::float2_t<L> texCoord;  // : TEXCOORD0
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::position, cg::Semantic::POSITION, "position"),
                        cg::bind(&Input::texCoord, cg::Semantic::TEXCOORD0, "texCoord")};
    }
  };

  template <class L>
  struct Output {
    cg::float4_t<L> oPosition;       // : POSITION
    cg::float2_t<L> oTexCoord;       // : TEXCOORD0
    cg::float3_t<L> lightDirection;  // : TEXCOORD1
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Output::oPosition, cg::Semantic::POSITION, "oPosition"),
                        cg::bind(&Output::oTexCoord, cg::Semantic::TEXCOORD0, "oTexCoord"),
                        cg::bind(&Output::lightDirection, cg::Semantic::TEXCOORD1, "lightDirection")};
    }
  };

  template <class L>
  static Output<L> main(const Input<L>& in, const Uniforms& u) {
    CG_TYPES(L);
    Output<L> out;
    out.oPosition = mul(u.modelViewProj, in.position);
    out.oTexCoord = in.texCoord;
    out.lightDirection = float3(u.lightPosition) - in.position.xyz();
    return out;
  }
};

}  // namespace cgprog
