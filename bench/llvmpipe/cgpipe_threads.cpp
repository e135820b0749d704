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
//
// --per-cpu-base (first count 1): each frame is also drawn at one thread pinned to each CPU the
// process may use, in turn, so that a machine whose CPUs run at different speeds (a shared host's
// vCPUs do, at times) is seen as such: the "average CPU" one-thread time is the harmonic mean of
// the per-CPU medians (n CPUs at rates 1/T_c together do the work in 1 / sum(1/T_c), n times
// faster than one CPU at the mean rate), and "balanced" speed-up = that time / median, whose
// ideal at n threads on n CPUs is n whatever the CPUs' speeds.
#include <sched.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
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
  bool per_cpu_base = false;
  std::string json_path;
};

/// The CPUs this process may run on, and pinning the calling thread to one of them or back.
struct Affinity {
  cpu_set_t all{};
  std::vector<int> cpus;
  Affinity() {
    CPU_ZERO(&all);
    if (sched_getaffinity(0, sizeof all, &all) != 0) throw std::runtime_error("cannot read the CPU affinity");
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &all)) cpus.push_back(c);
  }
  static void pin(int cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (sched_setaffinity(0, sizeof one, &one) != 0)
      throw std::runtime_error("cannot run on CPU " + std::to_string(cpu));
  }
  void restore() const {
    if (sched_setaffinity(0, sizeof all, &all) != 0) throw std::runtime_error("cannot restore the CPU affinity");
  }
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
  const Affinity aff;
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
        std::vector<std::vector<double>> per_cpu(o.per_cpu_base ? aff.cpus.size() : 0);
        const size_t bytes = static_cast<size_t>(size) * size * 4;
        const uint64_t h0 = image_hash(r[0]->rgba8().data(), bytes);
        bool pinned_identical = true;
        for (int f = 0; f < o.frames; ++f) {
          for (size_t c = 0; c < per_cpu.size(); ++c) {  // r[0] draws inline: all of it on that CPU
            Affinity::pin(aff.cpus[c]);
            r[0]->draw_frame();  // untimed: the move to this CPU leaves its caches cold for one frame
            const auto t0 = Clock::now();
            r[0]->draw_frame();
            per_cpu[c].push_back(lpbench::ms_since(t0));
            pinned_identical = pinned_identical && image_hash(r[0]->rgba8().data(), bytes) == h0;
          }
          if (!per_cpu.empty()) aff.restore();  // before the pools' frames: the caller is one of their threads
          for (size_t k = 0; k < r.size(); ++k) {
            const auto t0 = Clock::now();
            r[k]->draw_frame();
            ms[k].push_back(lpbench::ms_since(t0));
          }
        }
        const double base = lpbench::summarize(ms[0]).median;
        // The average CPU's one-thread time: the harmonic mean of the per-CPU medians.
        double rate = 0;
        json cpus = json::array();
        for (size_t c = 0; c < per_cpu.size(); ++c) {
          const lpbench::Summary s = lpbench::summarize(per_cpu[c]);
          rate += 1.0 / s.median;
          cpus.push_back({{"cpu", aff.cpus[c]}, {"ms", {{"median", s.median}, {"min", s.min}, {"max", s.max}}}});
        }
        const double average_cpu = per_cpu.empty() ? 0.0 : static_cast<double>(per_cpu.size()) / rate;
        for (size_t k = 0; k < r.size(); ++k) {
          const lpbench::Summary s = lpbench::summarize(ms[k]);
          json row = {{"scene", scene},
                      {"normalize", norm},
                      {"size", size},
                      {"threads", o.threads[k]},
                      {"ms", {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"p25", s.p25}, {"p75", s.p75}}},
                      {"fragments", stats.fragments_shaded},
                      {"speedup", base / s.median},
                      {"identical", image_hash(r[k]->rgba8().data(), bytes) == h0 && (k > 0 || pinned_identical)}};
          if (!per_cpu.empty()) {
            row["speedup_balanced"] = average_cpu / s.median;
            if (k == 0) row["one_thread_per_cpu"] = cpus, row["average_cpu_ms"] = average_cpu;
          }
          rows.push_back(std::move(row));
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
     << "bit-identical to the " << o.threads.front() << "-thread frame.\n\n";
  if (o.per_cpu_base)
    md << "Per CPU: the one-thread frames pinned to each CPU in turn (median ms); average CPU = their "
       << "harmonic mean; balanced speed-up = average CPU / median (ideal: the thread count, up to the "
       << "number of CPUs).\n\n";
  md << "| scene | normalize | size | threads | cgpipe ms | Mfrag/s | speed-up | efficiency |"
     << (o.per_cpu_base ? " one thread per CPU | balanced speed-up |" : "") << " image |\n"
     << "|---|---|---|---|---|---|---|---|" << (o.per_cpu_base ? "---|---|" : "") << "---|\n";
  for (const json& r : rows) {
    const double med = r["ms"]["median"], sp = r["speedup"];
    const int t = r["threads"];
    md << "| " << r["scene"].get<std::string>() << " | " << r["normalize"].get<std::string>() << " | "
       << r["size"].get<int>() << "² | " << t << " | " << fmt("%.2f", med) << " (" << fmt("%.2f", r["ms"]["min"])
       << "–" << fmt("%.2f", r["ms"]["max"]) << ") | "
       << fmt("%.0f", static_cast<double>(r["fragments"].get<uint64_t>()) / (med * 1e3)) << " | "
       << fmt("%.2f×", sp) << " | " << fmt("%.0f%%", 100.0 * sp * o.threads.front() / t) << " | ";
    if (o.per_cpu_base) {
      if (r.contains("one_thread_per_cpu")) {
        for (const json& c : r["one_thread_per_cpu"])
          md << "CPU " << c["cpu"].get<int>() << " " << fmt("%.2f", c["ms"]["median"]) << ", ";
        md << "average " << fmt("%.2f", r["average_cpu_ms"]);
      }
      md << " | " << fmt("%.2f×", r["speedup_balanced"]) << " | ";
    }
    md << (r["identical"].get<bool>() ? "identical" : "DIFFERS") << " |\n";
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
  app.add_flag("--per-cpu-base", o.per_cpu_base,
               "also draw each frame at one thread pinned to each CPU in turn, and give the speed-up against "
               "the average CPU (for machines whose CPUs differ in speed; the first thread count must be 1)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (o.per_cpu_base && o.threads.front() != 1) {
    std::fprintf(stderr, "cgpipe_threads: error: --per-cpu-base needs 1 as the first --threads count\n");
    return 2;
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
