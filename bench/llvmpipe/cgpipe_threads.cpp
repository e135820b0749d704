// cgpipe_threads: thread scaling of cgpipe on the Chapter 8 scenes of the llvmpipe comparison (the
// same BenchScene and the same clear + Pipeline::draw frame as cgpipe_vs_llvmpipe), for any list of
// thread counts, with the images checked bit-identical across them.
//
// It needs neither OSMesa nor OpenImageIO, so the `static` preset links it into one static binary
// that runs on a machine with more cores and none of the shared libraries (bench/README.md).
//
// Per scene, normalize method and size, one renderer per thread count is prepared; the timed frames
// go round-robin over the thread counts (frame 1 at every count, then frame 2 …), so a slow phase of
// a shared machine hits every count alike. Speed-up = median(first count) / median(this count).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cgpipe_side.h"
#include "summary.h"

namespace {

using json = nlohmann::json;
using lpbench::Clock;

struct Options {
  std::vector<std::string> scenes{"wall", "specular-wall", "torus"};
  std::vector<std::string> normalize{"cube", "math"};
  std::vector<int> sizes{1024, 2048};
  std::vector<int> threads;
  int frames = 15, warmup = 3;
  std::string json_path;
};

/// FNV-1a over the RGBA8 framebuffer: equal images have equal hashes, and a single differing byte
/// changes it (the comparison is exact, not a tolerance).
uint64_t image_hash(const uint8_t* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) {
      auto c = line.find(':');
      if (c != std::string::npos) return line.substr(line.find_first_not_of(' ', c + 1));
    }
  return "unknown CPU";
}

std::string isa() {
#if defined(__AVX512F__)
  return "AVX-512";
#elif defined(__AVX2__)
  return "AVX2";
#else
  return "SSE";
#endif
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

json run(const Options& o) {
  json rows = json::array();
  for (const std::string& scene : o.scenes)
    for (const std::string& norm : o.normalize)
      for (int size : o.sizes) {
        const lpbench::BenchScene b = lpbench::make_bench_scene(scene, size, norm == "math");
        std::vector<std::unique_ptr<lpbench::CgpipeRenderer>> r;
        for (int t : o.threads) r.push_back(std::make_unique<lpbench::CgpipeRenderer>(b, t));
        cgp::FrameStats stats;
        r[0]->draw_frame(&stats);
        for (int w = 0; w < o.warmup; ++w)
          for (auto& x : r) x->draw_frame();
        std::vector<std::vector<double>> ms(r.size());
        for (int f = 0; f < o.frames; ++f)
          for (size_t k = 0; k < r.size(); ++k) {
            const auto t0 = Clock::now();
            r[k]->draw_frame();
            ms[k].push_back(lpbench::ms_since(t0));
          }
        const size_t bytes = static_cast<size_t>(size) * size * 4;
        const uint64_t h0 = image_hash(r[0]->rgba8(), bytes);
        const double base = lpbench::summarize(ms[0]).median;
        for (size_t k = 0; k < r.size(); ++k) {
          const lpbench::Summary s = lpbench::summarize(ms[k]);
          rows.push_back({{"scene", scene},
                          {"normalize", norm},
                          {"size", size},
                          {"threads", o.threads[k]},
                          {"ms", {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"p25", s.p25}, {"p75", s.p75}}},
                          {"fragments", stats.fragments_shaded},
                          {"speedup", base / s.median},
                          {"identical", image_hash(r[k]->rgba8(), bytes) == h0}});
        }
        std::fprintf(stderr, "%s %s %d²: done\n", scene.c_str(), norm.c_str(), size);
      }
  return rows;
}

void print_markdown(const Options& o, const json& rows) {
  std::ostringstream md;
  md << "Machine: " << cpu_model() << ", " << std::thread::hardware_concurrency() << " hardware threads; built for "
     << isa() << ".\n\nms/frame: median (min–max) over " << o.frames << " frames after " << o.warmup
     << " warm-up frames, round-robin over the thread counts. Speed-up = median at " << o.threads.front()
     << " thread(s) / median; efficiency = speed-up × " << o.threads.front() << " / threads. Image: RGBA8 "
     << "bit-identical to the " << o.threads.front() << "-thread frame.\n\n"
     << "| scene | normalize | size | threads | cgpipe ms | Mfrag/s | speed-up | efficiency | image |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const json& r : rows) {
    const double med = r["ms"]["median"], sp = r["speedup"];
    const int t = r["threads"];
    md << "| " << r["scene"].get<std::string>() << " | " << r["normalize"].get<std::string>() << " | "
       << r["size"].get<int>() << "² | " << t << " | " << fmt("%.2f", med) << " (" << fmt("%.2f", r["ms"]["min"])
       << "–" << fmt("%.2f", r["ms"]["max"]) << ") | "
       << fmt("%.0f", static_cast<double>(r["fragments"].get<uint64_t>()) / (med * 1e3)) << " | "
       << fmt("%.2f×", sp) << " | " << fmt("%.0f%%", 100.0 * sp * o.threads.front() / t) << " | "
       << (r["identical"].get<bool>() ? "identical" : "DIFFERS") << " |\n";
  }
  std::cout << md.str();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int t = 1; t <= cores; t *= 2) o.threads.push_back(t);
  if (o.threads.back() != cores) o.threads.push_back(cores);

  CLI::App app{"Thread scaling of cgpipe on the Chapter 8 scenes of cgpipe_vs_llvmpipe; Markdown to stdout"};
  app.add_option("--scenes", o.scenes, "built-in scenes: wall, specular-wall, torus")
      ->delimiter(',')
      ->check(CLI::IsMember({"wall", "specular-wall", "torus"}))
      ->capture_default_str();
  app.add_option("--normalize", o.normalize, "cube, math")
      ->delimiter(',')
      ->check(CLI::IsMember({"cube", "math"}))
      ->capture_default_str();
  app.add_option("--sizes", o.sizes, "square framebuffer sizes")
      ->delimiter(',')
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  app.add_option("--threads", o.threads, "thread counts (the first is the speed-up's base); default 1, 2, 4 … cores")
      ->delimiter(',')
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--frames", o.frames, "timed frames per thread count")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--warmup", o.warmup, "untimed frames per thread count")->check(CLI::Range(0, 100000))->capture_default_str();
  app.add_option("--json", o.json_path, "also write every row as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  json rows;
  try {
    rows = run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cgpipe_threads: error: %s\n", e.what());
    return 3;
  }
  print_markdown(o, rows);
  if (!o.json_path.empty()) {
    const std::string tmp = o.json_path + ".tmp";
    std::ofstream f(tmp);
    f << json{{"cpu", cpu_model()}, {"hardware_threads", cores}, {"isa", isa()}, {"rows", rows}}.dump(1) << "\n";
    f.close();
    if (!f || std::rename(tmp.c_str(), o.json_path.c_str()) != 0) {
      std::remove(tmp.c_str());
      std::fprintf(stderr, "cgpipe_threads: error: cannot write '%s'\n", o.json_path.c_str());
      return 4;
    }
  }
  for (const json& r : rows)
    if (!r["identical"].get<bool>()) {
      std::fprintf(stderr, "cgpipe_threads: error: images differ between thread counts\n");
      return 1;
    }
  return 0;
}
