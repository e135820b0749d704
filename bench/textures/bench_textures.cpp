// Texture unit throughput: 2D samples/s per filter and precision (16-lane batches of 2x2 quads),
// cube lookups/s against math normalizations/s on the same vectors.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler.h"
#include "textures/sampler_reference.h"

namespace {

constexpr int kLanes = 16;     // one SIMD batch of fragments (4 quads)
constexpr int kFragments = 4096;

/// Quads of a surface mapped at about `texels_per_pixel` level-0 texels per pixel.
void make_quads(std::vector<float>& s, std::vector<float>& t, float texels_per_pixel, int size) {
  s.resize(kFragments);
  t.resize(kFragments);
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f), rot(0.0f, 6.2831853f);
  const float d = texels_per_pixel / static_cast<float>(size);
  for (int q = 0; q < kFragments; q += 4) {
    const float s0 = u(rng), t0 = u(rng), a = rot(rng);
    for (int i = 0; i < 4; ++i) {
      const float x = static_cast<float>(i & 1), y = static_cast<float>((i >> 1) & 1);
      s[q + i] = s0 + d * (std::cos(a) * x - std::sin(a) * y);
      t[q + i] = t0 + d * (std::sin(a) * x + std::cos(a) * y);
    }
  }
}

void BM_Sample2D(benchmark::State& state) {
  const auto filter = static_cast<tex::Filter>(state.range(0));
  const auto precision = static_cast<tex::Precision>(state.range(1));
  const bool reference = state.range(2) != 0;  // 1: the scalar reference path, for comparison
  static const tex::Texture2D map = tex::make_normal_map(tex::brick_height_field(128), {});
  tex::Sampler2D s{.texture = &map};
  s.state.min_filter = filter;
  s.state.precision = precision;
  std::vector<float> ss, tt;
  // range(3) 0: minified, lambda about 0.77 (two levels for trilinear); 1: magnified, as a wall
  // close to the camera (lambda about -1, level 0 alone).
  const bool magnified = state.range(3) != 0;
  make_quads(ss, tt, magnified ? 0.5f : 1.7f, 128);
  float out[4 * kLanes];
  for (auto _ : state) {
    for (int b = 0; b < kFragments; b += kLanes) {
      if (reference) tex::detail::sample2D_reference(s, ss.data() + b, tt.data() + b, kLanes, out);
      else tex::sample2D(s, ss.data() + b, tt.data() + b, kLanes, out);
      benchmark::DoNotOptimize(out);
    }
  }
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kFragments, benchmark::Counter::kIsRate);
  std::string label(tex::to_string(filter));  // appended: GCC 12 warns falsely on "/" + string
  label.append("/").append(tex::to_string(precision)).append(reference ? "/reference" : "/fast");
  label.append(magnified ? "/magnified" : "/minified");
  state.SetLabel(label);
}
BENCHMARK(BM_Sample2D)
    ->Args({static_cast<int>(tex::Filter::Nearest), 0, 0, 0})
    ->Args({static_cast<int>(tex::Filter::Nearest), 0, 1, 0})
    ->Args({static_cast<int>(tex::Filter::Linear), 0, 0, 0})
    ->Args({static_cast<int>(tex::Filter::Linear), 0, 1, 0})
    ->Args({static_cast<int>(tex::Filter::Linear), 1, 0, 0})
    ->Args({static_cast<int>(tex::Filter::Linear), 1, 1, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapNearest), 0, 0, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapNearest), 0, 1, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapLinear), 0, 0, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapLinear), 0, 1, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapLinear), 1, 0, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapLinear), 1, 1, 0})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapLinear), 0, 0, 1})
    ->Args({static_cast<int>(tex::Filter::LinearMipmapLinear), 0, 1, 1});

std::vector<float> directions(int axis) {
  std::mt19937 rng(7 + axis);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  std::vector<float> v(kFragments);
  for (auto& x : v) x = u(rng);
  return v;
}

void BM_SampleCube(benchmark::State& state) {
  static const tex::TextureCube cube = tex::make_normalization_cube(32);
  const auto method = static_cast<tex::NormalizeMethod>(state.range(0));
  tex::SamplerCube s{.texture = &cube, .method = method};
  s.state.precision = static_cast<tex::Precision>(state.range(1));
  s.state.seamless = state.range(2) != 0;
  const bool reference = state.range(3) != 0;
  const auto x = directions(0), y = directions(1), z = directions(2);
  float out[4 * kLanes];
  for (auto _ : state) {
    for (int b = 0; b < kFragments; b += kLanes) {
      if (reference) tex::detail::sampleCube_reference(s, x.data() + b, y.data() + b, z.data() + b, kLanes, out);
      else tex::sampleCube(s, x.data() + b, y.data() + b, z.data() + b, kLanes, out);
      benchmark::DoNotOptimize(out);
    }
  }
  state.counters["lookups/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kFragments, benchmark::Counter::kIsRate);
  std::string label(tex::to_string(method));
  if (method == tex::NormalizeMethod::CubeMap) {
    label.append("/").append(tex::to_string(s.state.precision));
    if (s.state.seamless) label.append("/seamless");
    label.append(reference ? "/reference" : "/fast");
  }
  state.SetLabel(label);
}
BENCHMARK(BM_SampleCube)
    ->Args({static_cast<int>(tex::NormalizeMethod::CubeMap), 0, 0, 0})
    ->Args({static_cast<int>(tex::NormalizeMethod::CubeMap), 0, 0, 1})
    ->Args({static_cast<int>(tex::NormalizeMethod::CubeMap), 1, 0, 0})
    ->Args({static_cast<int>(tex::NormalizeMethod::CubeMap), 1, 0, 1})
    ->Args({static_cast<int>(tex::NormalizeMethod::CubeMap), 0, 1, 0})
    ->Args({static_cast<int>(tex::NormalizeMethod::CubeMap), 0, 1, 1})
    ->Args({static_cast<int>(tex::NormalizeMethod::Math), 0, 0, 0})
    ->Args({static_cast<int>(tex::NormalizeMethod::Reference), 0, 0, 0})
    ->Args({static_cast<int>(tex::NormalizeMethod::None), 0, 0, 0});

}  // namespace

BENCHMARK_MAIN();
