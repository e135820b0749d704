// Scene benches: one frame of each built-in scene through a prepared cgprog::Renderer (textures,
// geometry and thread pool built once), at 400², 1024², 2048², cube map vs math normalize, 1 and 2
// threads. Counters: fragments/s (fragments shaded per second of wall time).
#include <benchmark/benchmark.h>

#include "programs/scene.h"

namespace {

void BM_Scene(benchmark::State& state, std::string name) {
  cgprog::Scene s = cgprog::builtin_scene(name);
  s.width = s.height = static_cast<int>(state.range(0));
  s.normalize_cube.method = state.range(1) ? tex::NormalizeMethod::Math : tex::NormalizeMethod::CubeMap;
  cgprog::RenderOptions o;
  o.threads = static_cast<int>(state.range(2));
  o.stats = true;
  cgprog::Renderer r(s, o);
  uint64_t fragments = 0;
  for (auto _ : state) {
    cgprog::RenderResult res = r.render();
    fragments += res.stats.fragments_shaded;
    benchmark::DoNotOptimize(res.framebuffer.rgba8());
  }
  state.counters["fragments/s"] = benchmark::Counter(static_cast<double>(fragments), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(state.range(1) ? "math" : "cube") + " threads=" + std::to_string(state.range(2)));
}

const int kRegistered = [] {
  for (const auto& n : cgprog::builtin_scene_names())
    benchmark::RegisterBenchmark(("scene/" + n).c_str(), BM_Scene, n)
        ->ArgsProduct({{400, 1024, 2048}, {0, 1}, {1, 2}})
        ->ArgNames({"size", "math", "threads"})
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
