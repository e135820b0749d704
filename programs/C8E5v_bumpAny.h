// C8E5v_bumpAny — The Cg Tutorial, Example 8-5 (p. 216; formula p. 215): rotate the object-space light
// vector into the texture space of any surface from its per-vertex normal and tangent.
//
//   void C8E5v_bumpAny(float3 position : POSITION,
//                      float3 normal   : NORMAL,
//                      float3 tangent  : TEXCOORD1,
//                      float2 texCoord : TEXCOORD0,
//                  out float4 oPosition      : POSITION,
//                  out float2 normalMapCoord : TEXCOORD0,
//                  out float3 lightDirection : TEXCOORD1,
//              uniform float3   lightPosition,  // object space
//              uniform float3   eyePosition,    // object space (set by the Toolkit port, unused)
//              uniform float4x4 modelViewProj)
//
// B = N x T, as the Toolkit's version of this file does ("corrects the book"); the book's printed
// listing used the other order, which gives -B. T and N are used as given, not normalized.
#pragma once

#include <tuple>

#include "programs/cg.h"

namespace cgprog {

struct C8E5v_bumpAny {
  static constexpr const char* kName = "C8E5v_bumpAny";

  struct Uniforms {
    cg::float3_t<float> lightPosition{0, 0, 0};  ///< object space
    cg::float3_t<float> eyePosition{0, 0, 0};    ///< object space; the program does not read it
    cg::float4x4_t<float> modelViewProj{};
  };

  template <class L>
  struct Input {
    cg::float3_t<L> position;  // : POSITION
    cg::float3_t<L> normal;    // : NORMAL
    cg::float3_t<L> tangent;   // : TEXCOORD1
    cg::float2_t<L> texCoord;  // : TEXCOORD0
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::position, cg::Semantic::POSITION, "position"),
                        cg::bind(&Input::normal, cg::Semantic::NORMAL, "normal"),
                        cg::bind(&Input::tangent, cg::Semantic::TEXCOORD1, "tangent"),
                        cg::bind(&Input::texCoord, cg::Semantic::TEXCOORD0, "texCoord")};
    }
  };

  template <class L>
  struct Output {
    cg::float4_t<L> oPosition;       // : POSITION
    cg::float2_t<L> normalMapCoord;  // : TEXCOORD0
    cg::float3_t<L> lightDirection;  // : TEXCOORD1
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Output::oPosition, cg::Semantic::POSITION, "oPosition"),
                        cg::bind(&Output::normalMapCoord, cg::Semantic::TEXCOORD0, "normalMapCoord"),
                        cg::bind(&Output::lightDirection, cg::Semantic::TEXCOORD1, "lightDirection")};
    }
  };

  template <class L>
  static Output<L> main(const Input<L>& in, const Uniforms& u) {
    CG_TYPES(L);
    Output<L> out;
    // Compute the position and pass the texture coordinate through
    out.oPosition = mul(u.modelViewProj, float4(in.position, L(1.0f)));
    out.normalMapCoord = in.texCoord;
    // Compute the binormal: N x T (the Toolkit's corrected order)
    float3 binormal = cross(in.normal, in.tangent);
    // Form a rotation matrix out of the vectors (rows T, B, N)
    float3x3 rotation = float3x3(in.tangent, binormal, in.normal);
    // Rotate the object-space light vector into texture space
    out.lightDirection = mul(rotation, float3(u.lightPosition) - in.position);
    return out;
  }
};

}  // namespace cgprog
