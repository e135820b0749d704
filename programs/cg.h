// Cg standard-library helpers the Chapter 8 programs use, over any lane type (pipeline/lanes.h):
//   expand(v)            = (v - 0.5) * 2, exactly as the book writes it (byte 128 -> +0.00392)
//   tex2D(sampler, uv)   -> float4, through tex::sample2D (SoA batch of lanes_v<L> fragments)
//   texCUBE(sampler, v)  -> float4, through tex::sampleCube; the SamplerCube's NormalizeMethod decides
//                           whether a real cube texture or a math normalization answers, so a program
//                           never changes when --normalize does.
//                           On 16 SIMD lanes the usual cases (textures/sampler_fast.h) run inline in
//                           the batch loop, with the same bits and counts as the call.
//   sincos(x, s, c)      Cg's sincos (std::sin / std::cos lane by lane, the same call for every lane kind)
// plus the Cg spellings sampler2D / samplerCUBE for Uniforms structs.
//
// With L = float (one fragment, n = 1) there are no derivatives: tex2D samples level 0 (lod 0).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

#include "pipeline/cg_types.h"
#include "textures/sampler.h"
#include "textures/sampler_fast.h"

namespace cg {

using sampler2D = tex::Sampler2D;
using samplerCUBE = tex::SamplerCube;

/// Expand a range-compressed vector: (v - 0.5) * 2.
template <class L>
float3_t<L> expand(const float3_t<L>& v) {
  return (v - 0.5f) * 2.0f;
}

/// tex2D(sampler, uv) for lanes_v<L> fragments at once (whole 2x2 quads when lanes_v<L> % 4 == 0).
/// In a batch of single pixels (cg::PixelLanes), the level of detail comes from each lane's quad
/// differences of the declared input, which must be uv itself.
template <class L>
float4_t<L> tex2D(const sampler2D& sampler, const float2_t<L>& uv) {
  [[maybe_unused]] tex::LaneDerivatives d{};
  [[maybe_unused]] const tex::LaneDerivatives* pd = nullptr;
  if constexpr (std::is_same_v<L, SimdLanes<tex::simd16::kW>>) {
    if (const PixelLanes* p = t_pixel_lanes) {
      if (p->input != static_cast<const void*>(&uv)) [[unlikely]] {
        std::fputs("cgpipe: internal error: tex2D in a batch of single pixels at an input other than its kLodInput\n",
                   stderr);
        std::abort();
      }
      d = {p->dsdx, p->dtdx, p->dsdy, p->dtdy};
      pd = &d;
    }
    tex::simd16::vf r[4];
    if (tex::fast::sample2D_inline(sampler, uv.x.v, uv.y.v, pd, r)) [[likely]] return {L(r[0]), L(r[1]), L(r[2]), L(r[3])};
  }
  constexpr int n = lanes_v<L>;
  alignas(64) float s[n], t[n], out[4 * n];
  store_lanes(uv.x, s);
  store_lanes(uv.y, t);
  if (pd != nullptr) tex::sample2D(sampler, s, t, *pd, n, out);
  else tex::sample2D(sampler, s, t, n, out);
  return {load_lanes<L>(out), load_lanes<L>(out + n), load_lanes<L>(out + 2 * n), load_lanes<L>(out + 3 * n)};
}

/// texCUBE(sampler, v): the cube texture, or the sampler's normalization method standing in for it.
template <class L>
float4_t<L> texCUBE(const samplerCUBE& sampler, const float3_t<L>& v) {
  if constexpr (std::is_same_v<L, SimdLanes<tex::simd16::kW>>) {
    tex::simd16::vf r[4];
    if (tex::fast::sampleCube_inline(sampler, v.x.v, v.y.v, v.z.v, r)) [[likely]] return {L(r[0]), L(r[1]), L(r[2]), L(r[3])};
  }
  constexpr int n = lanes_v<L>;
  alignas(64) float x[n], y[n], z[n], out[4 * n];
  store_lanes(v.x, x);
  store_lanes(v.y, y);
  store_lanes(v.z, z);
  tex::sampleCube(sampler, x, y, z, n, out);
  return {load_lanes<L>(out), load_lanes<L>(out + n), load_lanes<L>(out + 2 * n), load_lanes<L>(out + 3 * n)};
}

/// Cg's sincos(x, out s, out c).
template <class L>
void sincos(const L& x, L& s, L& c) {
  s = map_lanes(x, [](float a) { return std::sin(a); });
  c = map_lanes(x, [](float a) { return std::cos(a); });
}

}  // namespace cg
