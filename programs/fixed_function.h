// The fixed-function pipeline the Toolkit falls back to for its light marker (scenes 21–23): after
// the Cg profiles are disabled it draws glutSolidSphere with glColor3f and lighting off, i.e. an
// unlit sphere in one colour. Expressed as a tiny program pair:
//   FixedFunction_unlitVertex:   oPosition = modelViewProj * position; oColor = color (the glColor)
//   FixedFunction_unlitFragment: color = the interpolated COLOR0 (constant across the sphere)
#pragma once

#include <tuple>

#include "programs/cg.h"

namespace cgprog {

struct FixedFunction_unlitVertex {
  static constexpr const char* kName = "FixedFunction_unlitVertex";
  struct Uniforms {
    cg::float4x4_t<float> modelViewProj{};  ///< P x V x translate(light position)
    cg::float4_t<float> color{0.8f, 0.8f, 0.1f, 1.0f};
  };
  template <class L>
  struct Input {
    cg::float4_t<L> position;  // : POSITION
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::position, cg::Semantic::POSITION, "position")};
    }
  };
  template <class L>
  struct Output {
    cg::float4_t<L> oPosition;  // : POSITION
    cg::float4_t<L> oColor;     // : COLOR0
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Output::oPosition, cg::Semantic::POSITION, "oPosition"),
                        cg::bind(&Output::oColor, cg::Semantic::COLOR0, "oColor")};
    }
  };
  template <class L>
  static Output<L> main(const Input<L>& in, const Uniforms& u) {
    CG_TYPES(L);
    Output<L> out;
    out.oPosition = mul(u.modelViewProj, in.position);
    out.oColor = float4(u.color);
    return out;
  }
};

struct FixedFunction_unlitFragment {
  static constexpr const char* kName = "FixedFunction_unlitFragment";
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float4_t<L> color;  // : COLOR0
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::color, cg::Semantic::COLOR0, "color")};
    }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms&, Ctx&) {
    return in.color;
  }
};

}  // namespace cgprog
