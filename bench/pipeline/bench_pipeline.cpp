// Fill-rate benchmarks: full-screen quads through flat-colour and interpolate-only fragment
// programs, 1024^2 and 2048^2, 1 and 2 threads, Scalar vs Simd lanes; plus a scene of many small
// depth-tested triangles. Counters: Mfrag/s (rate) and the per-stage milliseconds of FrameStats.
// And the thread pool's own cost: one parallel_for of empty jobs after an idle gap.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tests/pipeline/simple_programs.h"

namespace {

using testprog::Vertex;
using F4 = cg::float4_t<float>;

/// Interpolate-only: reads 7 floats (TEXCOORD0 float4, TEXCOORD1 float3) and adds them.
struct InterpOnlyFP {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float4_t<L> v;
    cg::float3_t<L> n;
    static constexpr auto bindings() {
      return std::tuple{cg::bind(&Input::v, cg::Semantic::TEXCOORD0, "v"),
                        cg::bind(&Input::n, cg::Semantic::TEXCOORD1, "n")};
    }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>& in, const Uniforms&, Ctx&) {
    return cg::float4_t<L>(in.v.x + in.n.x, in.v.y + in.n.y, in.v.z + in.n.z, in.v.w);
  }
};

void report(benchmark::State& state, const cgp::FrameStats& s) {
  const double it = static_cast<double>(state.iterations());
  state.counters["Mfrag/s"] =
      benchmark::Counter(static_cast<double>(s.fragments_passed_depth) / 1e6, benchmark::Counter::kIsRate);
  state.counters["ms_vertex"] = s.ms_vertex / it;
  state.counters["ms_setup_bin"] = s.ms_setup_bin / it;
  state.counters["ms_raster"] = s.ms_raster_shade / it;
}

/// Args: size, threads, lanes (0 scalar, 1 simd).
template <class FP>
void BM_FullScreen(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const auto lanes = state.range(2) ? cgp::LaneMode::Simd : cgp::LaneMode::Scalar;
  cgp::Framebuffer fb(size, size);
  cgp::ThreadPool pool(threads);
  const std::vector<Vertex> v = {testprog::vtx(-1, -1, 0, 1, F4(0.1f, 0.2f, 0.3f, 1.0f), F4(0.0f)),
                                 testprog::vtx(1, -1, 0, 2, F4(0.9f, 0.2f, 0.3f, 1.0f), F4(0.1f)),
                                 testprog::vtx(1, 1, 0, 1, F4(0.9f, 0.8f, 0.3f, 1.0f), F4(0.2f)),
                                 testprog::vtx(-1, 1, 0, 2, F4(0.1f, 0.8f, 0.7f, 1.0f), F4(0.3f))};
  cgp::RasterState st;
  st.topology = cgp::Topology::Quads;
  cgp::FrameStats stats;
  const cgp::DrawOptions o{&pool, lanes, &stats, nullptr};
  for (auto _ : state) {
    cgp::Pipeline<testprog::PassVP, FP>::draw(fb, st, v, {}, {}, {}, o);
    benchmark::ClobberMemory();
  }
  report(state, stats);
}

/// Many small depth-tested triangles (about the torus's count and size class).
void BM_SmallTriangles(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const auto lanes = state.range(2) ? cgp::LaneMode::Simd : cgp::LaneMode::Scalar;
  cgp::Framebuffer fb(size, size, {.depth = true});
  cgp::ThreadPool pool(threads);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Vertex> v;
  for (int i = 0; i < 1600; ++i) {
    const float cx = u(rng), cy = u(rng), z = u(rng) * 0.9f;
    for (int k = 0; k < 3; ++k)
      v.push_back(testprog::vtx(cx + 0.08f * u(rng), cy + 0.08f * u(rng), z, 1, F4(u(rng)), F4(u(rng))));
  }
  cgp::RasterState st;
  st.depth_test = true;
  cgp::FrameStats stats;
  const cgp::DrawOptions o{&pool, lanes, &stats, nullptr};
  for (auto _ : state) {
    fb.clear({0, 0, 0, 0}, 1.0f);
    cgp::Pipeline<testprog::PassVP, InterpOnlyFP>::draw(fb, st, v, {}, {}, {}, o);
    benchmark::ClobberMemory();
  }
  report(state, stats);
}

/// Thread counts to measure: CGPIPE_BENCH_THREADS="1,2,4,8,16" (default "1,2").
std::vector<int> bench_threads() {
  std::vector<int> out;
  const char* env = std::getenv("CGPIPE_BENCH_THREADS");
  std::string s = env && *env ? env : "1,2";
  size_t pos = 0;
  while (pos < s.size()) {
    const size_t comma = s.find(',', pos);
    const int t = std::atoi(s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos).c_str());
    if (t >= 1 && t <= 256) out.push_back(t);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (out.empty()) out = {1, 2};
  return out;
}

/// The pool's round trip: one parallel_for of `jobs` empty jobs, timed alone, after the caller
/// has been busy for gap_us (the serial part of a frame between two batches; the workers sleep
/// meanwhile and must be woken). Args: threads, jobs, gap_us. Manual time: the gap is not
/// counted.
void BM_PoolRoundTrip(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const int threads = static_cast<int>(state.range(0)), jobs = static_cast<int>(state.range(1));
  const auto gap = std::chrono::microseconds(state.range(2));
  cgp::ThreadPool pool(threads);
  std::vector<int> hit(static_cast<size_t>(jobs));
  for (auto _ : state) {
    const auto busy_until = Clock::now() + gap;
    while (Clock::now() < busy_until) {
    }
    const auto t0 = Clock::now();
    pool.parallel_for(jobs, [&](int i) { hit[static_cast<size_t>(i)] += 1; });
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  benchmark::DoNotOptimize(hit.data());
}

void fill_args(benchmark::internal::Benchmark* b) {
  for (int size : {1024, 2048})
    for (int threads : bench_threads())
      for (int lanes : {0, 1}) b->Args({size, threads, lanes});
  b->ArgNames({"size", "threads", "simd"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK_TEMPLATE(BM_FullScreen, testprog::FlatFP)->Apply(fill_args);
BENCHMARK_TEMPLATE(BM_FullScreen, InterpOnlyFP)->Apply(fill_args);
BENCHMARK(BM_SmallTriangles)
    ->Args({1024, 1, 1})
    ->Args({1024, 2, 1})
    ->Args({1024, 1, 0})
    ->ArgNames({"size", "threads", "simd"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK(BM_PoolRoundTrip)
    ->ArgsProduct({{2}, {2, 1024}, {0, 50, 300}})
    ->ArgNames({"threads", "jobs", "gap_us"})
    ->Unit(benchmark::kMicrosecond)
    ->UseManualTime();

BENCHMARK_MAIN();
