// Varying layout: which vertex outputs the fragment program reads, matched at compile time.
//
// The fragment Input's bindings() are matched by Semantic against the vertex Output's bindings().
// Only matched varyings are carried through clipping and interpolated; the layout is a flat array
// of K floats per vertex: fragment binding j occupies floats [offset[j], offset[j] + comps[j]),
// filled from the first comps[j] components of the matching vertex output.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "cg_types.h"

namespace cgp::detail {

template <class Tuple>
constexpr auto binding_semantics(const Tuple& t) {
  return std::apply([](const auto&... b) { return std::array<cg::Semantic, sizeof...(b)>{b.semantic...}; }, t);
}
template <class Tuple>
constexpr auto binding_components(const Tuple& t) {
  return std::apply(
      [](const auto&... b) { return std::array<int, sizeof...(b)>{std::remove_cvref_t<decltype(b)>::components...}; },
      t);
}
template <class Tuple>
constexpr auto binding_names(const Tuple& t) {
  return std::apply([](const auto&... b) { return std::array<const char*, sizeof...(b)>{b.name...}; }, t);
}

template <size_t N>
constexpr int find_semantic(const std::array<cg::Semantic, N>& s, cg::Semantic x) {
  for (size_t i = 0; i < N; ++i)
    if (s[i] == x) return static_cast<int>(i);
  return -1;
}

template <class VP, class FP>
struct VaryingLayout {
  using VOut = typename VP::template Output<float>;
  using FIn = typename FP::template Input<float>;
  static constexpr auto vbind = VOut::bindings();
  static constexpr auto fbind = FIn::bindings();
  static constexpr int kVertexOutputs = static_cast<int>(std::tuple_size_v<std::remove_cvref_t<decltype(vbind)>>);
  static constexpr int kInputs = static_cast<int>(std::tuple_size_v<std::remove_cvref_t<decltype(fbind)>>);
  static constexpr auto vsem = binding_semantics(vbind);
  static constexpr auto vcomp = binding_components(vbind);
  static constexpr auto fsem = binding_semantics(fbind);
  static constexpr auto fcomp = binding_components(fbind);
  static constexpr auto fname = binding_names(fbind);

  static constexpr int kPosition = find_semantic(vsem, cg::Semantic::POSITION);
  static_assert(kPosition >= 0, "cgpipe: the vertex program's Output must bind a POSITION (clip-space float4)");
  static_assert(kPosition < 0 || vcomp[kPosition < 0 ? 0 : kPosition] == 4,
                "cgpipe: the vertex program's POSITION output must be a float4");

  static constexpr std::array<int, kInputs> match = [] {
    std::array<int, kInputs> m{};
    for (int j = 0; j < kInputs; ++j) m[j] = find_semantic(vsem, fsem[j]);
    return m;
  }();
  static constexpr bool all_matched = [] {
    for (int j = 0; j < kInputs; ++j)
      if (match[j] < 0) return false;
    return true;
  }();
  static_assert(all_matched,
                "cgpipe: a fragment program Input binding has no vertex program Output binding with the same "
                "Semantic (check the semantics in both bindings() tuples)");
  static constexpr bool enough_components = [] {
    for (int j = 0; j < kInputs; ++j)
      if (match[j] >= 0 && vcomp[match[j]] < fcomp[j]) return false;
    return true;
  }();
  static_assert(enough_components,
                "cgpipe: a fragment program Input binding has more components than the vertex program Output "
                "binding of the same Semantic");

  static constexpr std::array<int, kInputs> offset = [] {
    std::array<int, kInputs> o{};
    int k = 0;
    for (int j = 0; j < kInputs; ++j) {
      o[j] = k;
      k += fcomp[j];
    }
    return o;
  }();
  /// Interpolated floats per vertex / fragment.
  static constexpr int K = [] {
    int k = 0;
    for (int j = 0; j < kInputs; ++j) k += fcomp[j];
    return k;
  }();

  /// Copy POSITION and the read varyings of one vertex output into pos[4] and var[K].
  static void extract(const VOut& out, float* pos, float* var) {
    const auto& p = out.*(std::get<(kPosition < 0 ? 0 : kPosition)>(vbind).member);
    pos[0] = p[0];
    pos[1] = p[1];
    pos[2] = p[2];
    pos[3] = p[3];
    extract_varyings(out, var, std::make_index_sequence<kInputs>{});
  }
  template <size_t... J>
  static void extract_varyings([[maybe_unused]] const VOut& out, [[maybe_unused]] float* var, std::index_sequence<J...>) {
    (extract_one<J>(out, var), ...);
  }
  template <size_t J>
  static void extract_one(const VOut& out, float* var) {
    const auto& m = out.*(std::get<(match[J] < 0 ? 0 : match[J])>(vbind).member);
    for (int c = 0; c < fcomp[J]; ++c) var[offset[J] + c] = m[c];
  }

  /// The fragment Input binding named `name`, or -1.
  static constexpr int input_index(std::string_view name) {
    for (int j = 0; j < kInputs; ++j)
      if (std::string_view(fname[j]) == name) return j;
    return -1;
  }

  /// Fill a fragment Input<L> from SoA lanes: soa[f * stride + lane] for interpolated float f
  /// (stride: lanes_v<L> unless given).
  template <class L>
  static void fill_input(typename FP::template Input<L>& in, const float* soa, int stride = cg::lanes_v<L>) {
    fill_inputs<L>(in, soa, stride, std::make_index_sequence<kInputs>{});
  }
  template <class L, size_t... J>
  static void fill_inputs([[maybe_unused]] typename FP::template Input<L>& in, [[maybe_unused]] const float* soa,
                          [[maybe_unused]] int stride, std::index_sequence<J...>) {
    [[maybe_unused]] constexpr auto b = FP::template Input<L>::bindings();
    (fill_one<L, J>(in.*(std::get<J>(b).member), soa, stride), ...);
  }
  template <class L, size_t J, class M>
  static void fill_one(M& m, const float* soa, int stride) {
    for (int c = 0; c < fcomp[J]; ++c) m[c] = cg::load_lanes<L>(soa + (offset[J] + c) * stride);
  }
};

}  // namespace cgp::detail
