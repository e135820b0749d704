// Small vertex/fragment program pairs for the pipeline tests and benches.
#pragma once

#include <cmath>
#include <tuple>

#include "pipeline/cg_types.h"
#include "pipeline/pipeline.h"

namespace testprog {

using cg::Semantic;

/// Pass-through vertex program: clip position in, clip position out, three float4 attributes.
struct PassVP {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float4_t<L> position, a0, a1, a2;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::position, Semantic::POSITION, "position"),
                        cg::bind(&Input::a0, Semantic::TEXCOORD0, "a0"),
                        cg::bind(&Input::a1, Semantic::TEXCOORD1, "a1"),
                        cg::bind(&Input::a2, Semantic::TEXCOORD2, "a2")};
    }
  };
  template <class L>
  struct Output {
    cg::float4_t<L> position, a0;
    cg::float3_t<L> a1;
    cg::float4_t<L> a2;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Output::position, Semantic::POSITION, "oPosition"),
                        cg::bind(&Output::a0, Semantic::TEXCOORD0, "oA0"),
                        cg::bind(&Output::a1, Semantic::TEXCOORD1, "oA1"),
                        cg::bind(&Output::a2, Semantic::TEXCOORD2, "oA2")};
    }
  };
  template <class L>
  static Output<L> main(const Input<L>& in, const Uniforms&) {
    Output<L> o;
    o.position = in.position;
    o.a0 = in.a0;
    o.a1 = in.a1.xyz();
    o.a2 = in.a2;
    return o;
  }
};
using Vertex = PassVP::Input<float>;

inline Vertex vtx(float x, float y, float z, float w, cg::float4_t<float> a0 = cg::float4_t<float>(0.0f),
                  cg::float4_t<float> a1 = cg::float4_t<float>(0.0f)) {
  Vertex v;
  v.position = {x, y, z, w};
  v.a0 = a0;
  v.a1 = a1;
  v.a2 = cg::float4_t<float>(0.0f);
  return v;
}

/// Flat colour: reads no varying.
struct FlatFP {
  struct Uniforms {
    cg::float4_t<float> color{1.0f, 1.0f, 1.0f, 1.0f};
  };
  template <class L>
  struct Input {
    static constexpr auto bindings() { return std::tuple<>{}; }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>&, const Uniforms& u, Ctx&) {
    return cg::float4_t<L>(u.color);
  }
};

/// Outputs the interpolated TEXCOORD0 as colour (and records it for dumps).
struct InterpFP {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float4_t<L> v;
    static constexpr auto bindings() { return std::tuple{cg::bind(&Input::v, Semantic::TEXCOORD0, "v")}; }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms&, Ctx& ctx) {
    ctx.record("v_times_2", in.v.xy() * L(2.0f));
    return in.v;
  }
};

/// Reads only TEXCOORD1 (3 floats) of the three varyings PassVP writes.
struct OneVaryingFP {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float3_t<L> dir;
    static constexpr auto bindings() { return std::tuple{cg::bind(&Input::dir, Semantic::TEXCOORD1, "lightDir")}; }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms&, Ctx&) {
    return cg::float4_t<L>(in.dir, L(1.0f));
  }
};

/// A non-trivial program: derivatives, sqrt, division, pow, normalize, select.
struct FancyFP {
  struct Uniforms {
    float k = 3.0f;
  };
  template <class L>
  struct Input {
    cg::float4_t<L> v;
    cg::float3_t<L> n;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::v, Semantic::TEXCOORD0, "v"), cg::bind(&Input::n, Semantic::TEXCOORD1, "n")};
    }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms& u, Ctx& ctx) {
    CG_TYPES(L);
    const L dx = cg::ddx(in.v.x), dy = cg::ddy(in.v.y);
    const float3 n = cg::normalize(in.n + float3(0.25f));
    const L len = cg::sqrt(dx * dx + dy * dy + L(1e-6f));
    const L q = in.v.z / (L(1.0f) + cg::abs(in.v.w));
    const L s = cg::pow(cg::saturate(n.z), L(u.k));
    const L r = cg::select(q > L(0.5f), q, L(1.0f) - q);
    ctx.record("len", len);
    return float4(cg::saturate(len * L(50.0f)), r, s, cg::saturate(n.x * L(0.5f) + L(0.5f)));
  }
};

}  // namespace testprog
