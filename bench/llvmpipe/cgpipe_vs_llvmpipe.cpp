// cgpipe_vs_llvmpipe: the Chapter 8 scenes through cgpipe and through Mesa's llvmpipe (OSMesa),
// frame by frame in the same process, with the same vertices, matrices, uniforms and texture bytes.
//
// A plain main rather than Google Benchmark: llvmpipe reads LP_NUM_THREADS and GALLIUM_DRIVER once
// per process, so each thread count (and softpipe) runs in a child process of this program, and the
// two renderers must alternate frame by frame and have their images compared — neither fits the
// one-function-per-benchmark model.
//
//   parent: spawns `--child` runs (LP_NUM_THREADS = 0, 1, 2 …; GALLIUM_DRIVER = softpipe), reads their
//           JSON results and image dumps, compares llvmpipe and cgpipe against softpipe, prints
//           Markdown (and --json FILE).
//   child:  for each scene, normalize method and size: prepares both renderers, times the first
//           frame, warms up, then alternates timed frames (GL: clear + draw + glFinish; cgpipe:
//           clear + Pipeline::draw), compares final images and coverage-only renders.
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cgpipe_side.h"
#include "gl_reference.h"
#include "image_compare.h"
#include "summary.h"

extern char** environ;

namespace {

using json = nlohmann::json;
using lpbench::Clock;
namespace fs = std::filesystem;

using lpbench::ms_since;
using lpbench::Summary;
using lpbench::summarize;

json to_json(const Summary& s) {
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"p25", s.p25}, {"p75", s.p75}};
}
json to_json(const lpbench::Diff& d) {
  return {{"pixels", d.pixels},         {"covered_a", d.covered_a},   {"covered_b", d.covered_b},
          {"coverage_differs", d.coverage_differs}, {"compared", d.compared}, {"max_abs", d.max_abs},
          {"mean_abs", d.mean_abs},     {"differ_any", d.differ_any}, {"differ_gt1", d.differ_gt1},
          {"differ_gt4", d.differ_gt4}};
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}
std::vector<int> split_ints(const std::string& s) {
  std::vector<int> out;
  for (const auto& x : split(s)) out.push_back(std::stoi(x));
  return out;
}

void write_file(const fs::path& p, const uint8_t* data, size_t n) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
  if (!f) throw std::runtime_error("cannot write " + p.string());
}
std::vector<uint8_t> read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + p.string());
  return {std::istreambuf_iterator<char>(f), {}};
}

struct Options {
  std::string scenes = "wall,specular-wall,torus";
  std::string normalize = "cube,math";
  std::string sizes = "512,1024,2048";
  std::string threads = "1,2";
  std::string inline_sizes = "512";  // LP_NUM_THREADS=0 (and cgpipe inline) rows only at these sizes
  int frames = 15, warmup = 3;
  int softpipe_size = 512, softpipe_frames = 5;
  std::string json_path;
  std::string keep_images;
  int pin_cpu = -1;  // >= 0: the one-thread and inline children run wholly on this CPU
  // child only
  std::string child_driver;  // "llvmpipe" or "softpipe"
  int child_threads = 1;
  bool child_no_cgpipe = false;
  std::string child_result, child_images;
  int image_size = 512;
};

std::string image_name(const std::string& who, int threads, const std::string& scene, const std::string& norm,
                       int size, const char* kind) {
  return who + "_t" + std::to_string(threads) + "_" + scene + "_" + norm + "_" + std::to_string(size) + "_" + kind +
         ".rgba";
}

// ---- child --------------------------------------------------------------------------------------

/// Pins the calling thread, and so every thread it starts afterwards (llvmpipe's rasterizer
/// threads, cgpipe's pool), to one CPU.
void pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    throw std::runtime_error("--pin-one-thread " + std::to_string(cpu) + ": cannot run on that CPU (" +
                             std::strerror(errno) + ")");
}

int run_child(const Options& o) {
  // Before the GL context exists: its threads inherit the affinity.
  if (o.pin_cpu >= 0 && o.child_threads <= 1) pin_to_cpu(o.pin_cpu);
  lpbench::GlReference gl;
  json out;
  out["driver"] = o.child_driver;
  out["threads"] = o.child_threads;
  out["renderer"] = gl.renderer();
  out["version"] = gl.version();
  std::fprintf(stderr, "child %s threads=%d: GL_RENDERER \"%s\", GL_VERSION \"%s\"\n", o.child_driver.c_str(),
               o.child_threads, gl.renderer().c_str(), gl.version().c_str());
  if (gl.renderer().find(o.child_driver) == std::string::npos) {
    std::fprintf(stderr, "error: GL_RENDERER \"%s\" is not %s\n", gl.renderer().c_str(), o.child_driver.c_str());
    return 3;
  }
  const bool with_cgpipe = !o.child_no_cgpipe;
  json runs = json::array();
  for (const std::string& scene : split(o.scenes))
    for (const std::string& norm : split(o.normalize))
      for (int size : split_ints(o.sizes)) {
        std::fprintf(stderr, "  %s %s %d² ...\n", scene.c_str(), norm.c_str(), size);
        lpbench::BenchScene b = lpbench::make_bench_scene(scene, size, norm == "math");
        json r = {{"scene", scene}, {"normalize", norm}, {"size", size}, {"threads", o.child_threads}};
        gl.prepare(b.ref);
        r["gl_compile_ms"] = gl.last_compile_ms();
        r["gl_upload_ms"] = gl.last_upload_ms();
        auto t0 = Clock::now();
        gl.draw_frame();
        r["gl_first_ms"] = ms_since(t0);
        std::unique_ptr<lpbench::CgpipeRenderer> cg;
        if (with_cgpipe) {
          t0 = Clock::now();
          cg = std::make_unique<lpbench::CgpipeRenderer>(b, o.child_threads);
          r["cg_prepare_ms"] = ms_since(t0);
          t0 = Clock::now();
          cg->draw_frame();
          r["cg_first_ms"] = ms_since(t0);
        }
        for (int i = 0; i < o.warmup; ++i) {
          gl.draw_frame();
          if (cg) cg->draw_frame();
        }
        std::vector<double> tg, tc;
        for (int i = 0; i < o.frames; ++i) {
          // Alternate which renderer goes first, so neither always runs on a cache warmed by the other.
          const bool gl_first = (i % 2 == 0) || !cg;
          if (!gl_first) {
            t0 = Clock::now();
            cg->draw_frame();
            tc.push_back(ms_since(t0));
          }
          t0 = Clock::now();
          gl.draw_frame();
          tg.push_back(ms_since(t0));
          if (gl_first && cg) {
            t0 = Clock::now();
            cg->draw_frame();
            tc.push_back(ms_since(t0));
          }
        }
        r["gl_ms"] = to_json(summarize(tg));
        r["gl_samples"] = tg;
        const size_t bytes = static_cast<size_t>(size) * size * 4;
        std::vector<uint8_t> gl_img(gl.rgba8(), gl.rgba8() + bytes);
        gl.draw_coverage();
        std::vector<uint8_t> gl_cov_img(gl.rgba8(), gl.rgba8() + bytes);
        const auto gl_cov = lpbench::coverage_mask(gl_cov_img.data(), size, size);
        // Self-check of the not-clear-colour mask against the real coverage render (GL side).
        uint8_t gl_clear[4];
        gl.draw_clear();  // the clear colour as this driver stores it
        std::memcpy(gl_clear, gl.rgba8(), 4);
        const auto gl_nc = lpbench::not_clear_mask(gl_img.data(), size, size, gl_clear);
        r["gl_clear_rgba8"] = {gl_clear[0], gl_clear[1], gl_clear[2], gl_clear[3]};
        r["gl_covered"] = std::count(gl_cov.begin(), gl_cov.end(), 1);
        r["gl_notclear_vs_coverage"] = static_cast<uint64_t>(
            std::inner_product(gl_cov.begin(), gl_cov.end(), gl_nc.begin(), uint64_t{0}, std::plus<>(),
                               [](uint8_t a, uint8_t c) { return static_cast<uint64_t>(a != c); }));
        if (cg) {
          r["cg_ms"] = to_json(summarize(tc));
          r["cg_samples"] = tc;
          const std::vector<uint8_t> cg_img = cg->rgba8();
          cgp::FrameStats st;
          t0 = Clock::now();
          cg->draw_frame(&st);
          r["cg_stats_frame_ms"] = ms_since(t0);
          r["cg_stats"] = json::parse(st.to_json());
          r["cg_stage"] = {{"ms_vertex", st.ms_vertex},
                           {"ms_setup_bin", st.ms_setup_bin},
                           {"ms_raster_shade", st.ms_raster_shade},
                           {"fragments_shaded", st.fragments_shaded},
                           {"helper_lanes", st.helper_lanes},
                           {"quads", st.quads},
                           {"triangles_in", st.triangles_in},
                           {"tiles_empty", st.tiles_empty},
                           {"tiles_partial", st.tiles_partial},
                           {"tiles_full", st.tiles_full}};
          cg->draw_coverage();
          const std::vector<uint8_t> cg_cov_img = cg->rgba8();
          const auto cg_cov = lpbench::coverage_mask(cg_cov_img.data(), size, size);
          const auto clear = cg->clear_rgba8();
          r["cg_clear_rgba8"] = {clear[0], clear[1], clear[2], clear[3]};
          const auto cg_nc = lpbench::not_clear_mask(cg_img.data(), size, size, clear.data());
          r["cg_covered"] = std::count(cg_cov.begin(), cg_cov.end(), 1);
          r["cg_notclear_vs_coverage"] = static_cast<uint64_t>(
              std::inner_product(cg_cov.begin(), cg_cov.end(), cg_nc.begin(), uint64_t{0}, std::plus<>(),
                                 [](uint8_t a, uint8_t c) { return static_cast<uint64_t>(a != c); }));
          r["diff_cg_gl"] = to_json(lpbench::compare(cg_img.data(), cg_cov, gl_img.data(), gl_cov, size, size));
          if (size == o.image_size && !o.child_images.empty()) {
            write_file(fs::path(o.child_images) / image_name("cgpipe", o.child_threads, scene, norm, size, "color"),
                       cg_img.data(), bytes);
            write_file(fs::path(o.child_images) / image_name("cgpipe", o.child_threads, scene, norm, size, "cov"),
                       cg_cov_img.data(), bytes);
          }
        }
        if (size == o.image_size && !o.child_images.empty()) {
          write_file(fs::path(o.child_images) / image_name(o.child_driver, o.child_threads, scene, norm, size, "color"),
                     gl_img.data(), bytes);
          write_file(fs::path(o.child_images) / image_name(o.child_driver, o.child_threads, scene, norm, size, "cov"),
                     gl_cov_img.data(), bytes);
        }
        runs.push_back(r);
      }
  out["runs"] = runs;
  std::ofstream f(o.child_result);
  f << out.dump(1) << "\n";
  return f ? 0 : 4;
}

// ---- parent -------------------------------------------------------------------------------------

int spawn_child(const std::vector<std::string>& args, const std::vector<std::pair<std::string, std::string>>& env) {
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) {
    std::string s = *e;
    bool replaced = false;
    for (const auto& [k, v] : env) replaced |= s.rfind(k + "=", 0) == 0;
    if (!replaced) envs.push_back(s);
  }
  for (const auto& [k, v] : env) envs.push_back(k + "=" + v);
  std::vector<char*> argv, envp;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (const auto& e : envs) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), envp.data()) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string ms_cell(const json& s) {
  return fmt("%.2f", s["median"].get<double>()) + " (" + fmt("%.2f", s["min"].get<double>()) + "–" +
         fmt("%.2f", s["max"].get<double>()) + ")";
}
std::string diff_cell(const json& d) {
  const double n = std::max<double>(1.0, d["compared"].get<double>());
  return std::to_string(d["max_abs"].get<int>()) + " / " + fmt("%.3f", d["mean_abs"].get<double>()) + " / " +
         fmt("%.2f", 100.0 * d["differ_any"].get<double>() / n) + "% / " +
         fmt("%.3f", 100.0 * d["differ_gt4"].get<double>() / n) + "%";
}

std::string machine_line() {
  std::string model = "unknown CPU";
  std::ifstream cpu("/proc/cpuinfo");
  bool avx512 = false;
  for (std::string line; std::getline(cpu, line);) {
    if (line.rfind("model name", 0) == 0 && model == "unknown CPU") model = line.substr(line.find(':') + 2);
    if (line.rfind("flags", 0) == 0) avx512 = line.find(" avx512f") != std::string::npos;
  }
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M %Z", std::localtime(&now));
  return model + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores, AVX-512 " + (avx512 ? "yes" : "no") +
         ", load average " + fmt("%.2f", load[0]) + " at start, " + date;
}

int run_parent(const Options& o, const std::string& self) {
  fs::path dir = o.keep_images.empty() ? fs::temp_directory_path() / ("cgpipe_vs_llvmpipe." + std::to_string(getpid()))
                                       : fs::path(o.keep_images);
  fs::create_directories(dir);
  const std::string machine = machine_line();
  struct Child {
    std::string driver;
    int threads;
    std::string sizes;
    int frames;
    bool cgpipe;
  };
  std::vector<Child> children;
  if (!o.inline_sizes.empty()) children.push_back({"llvmpipe", 0, o.inline_sizes, o.frames, true});
  for (int t : split_ints(o.threads)) children.push_back({"llvmpipe", t, o.sizes, o.frames, true});
  if (o.softpipe_size > 0)
    children.push_back({"softpipe", 1, std::to_string(o.softpipe_size), o.softpipe_frames, false});

  json all = {{"machine", machine}, {"children", json::array()}};
  for (const Child& c : children) {
    const fs::path result = dir / ("result_" + c.driver + "_t" + std::to_string(c.threads) + ".json");
    std::vector<std::string> args = {self, "--child", c.driver, "--child-threads", std::to_string(c.threads),
                                     "--child-result", result.string(), "--child-images", dir.string(),
                                     "--scenes", o.scenes, "--normalize", o.normalize, "--sizes", c.sizes,
                                     "--frames", std::to_string(c.frames), "--warmup", std::to_string(o.warmup),
                                     "--image-size", std::to_string(o.image_size)};
    if (!c.cgpipe) args.push_back("--child-no-cgpipe");
    if (o.pin_cpu >= 0) args.insert(args.end(), {"--pin-one-thread", std::to_string(o.pin_cpu)});
    std::fprintf(stderr, "running %s with LP_NUM_THREADS=%d, sizes %s\n", c.driver.c_str(), c.threads, c.sizes.c_str());
    const int rc = spawn_child(args, {{"GALLIUM_DRIVER", c.driver},
                                      {"LP_NUM_THREADS", std::to_string(c.threads)},
                                      // Always measure the JIT compile in the first frame, not a disk-cache hit.
                                      {"MESA_SHADER_CACHE_DISABLE", "true"}});
    if (rc != 0) {
      std::fprintf(stderr, "error: child %s LP_NUM_THREADS=%d exited with %d\n", c.driver.c_str(), c.threads, rc);
      return 1;
    }
    std::ifstream f(result);
    all["children"].push_back(json::parse(f));
  }

  // ---- tables ----
  std::ostringstream md;
  md << "Machine: " << machine << ".\n";
  if (o.pin_cpu >= 0)
    md << "One-thread and inline rows (and softpipe): the whole child process pinned to CPU " << o.pin_cpu
       << " (both renderers' threads on one core); other rows unpinned.\n";
  for (const auto& c : all["children"])
    md << "- " << c["driver"].get<std::string>() << " LP_NUM_THREADS=" << c["threads"].get<int>() << ": GL_RENDERER \""
       << c["renderer"].get<std::string>() << "\", " << c["version"].get<std::string>() << "\n";
  md << "\nms/frame: median (min–max) over " << o.frames << " frames after " << o.warmup
     << " warm-up frames, alternating cgpipe and llvmpipe. Speed-up = llvmpipe median / cgpipe median. "
        "Mfrag/s = covered pixels / median. First frame: cgpipe's first draw after preparation; llvmpipe's "
        "first draw after link (includes the LLVM compile of the shader variants; Mesa's disk shader cache is off). Colour: max / mean |Δ| "
        "(1/255, RGB, pixels covered in both) / share of pixels differing at all / share differing by more than 4.\n\n";
  md << "| scene | normalize | size | threads | cgpipe ms | llvmpipe ms | speed-up | cgpipe Mfrag/s | llvmpipe Mfrag/s "
        "| first frame cg / lp ms | coverage differs (px) | colour cg vs lp |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  json rows = json::array();
  for (const auto& c : all["children"]) {
    if (c["driver"] != "llvmpipe") continue;
    for (const auto& r : c["runs"]) {
      const double cg = r["cg_ms"]["median"], lp = r["gl_ms"]["median"];
      const double frags = r["gl_covered"];
      md << "| " << r["scene"].get<std::string>() << " | " << r["normalize"].get<std::string>() << " | "
         << r["size"].get<int>() << "² | " << (r["threads"].get<int>() == 0 ? std::string("0 (inline)")
                                                                           : std::to_string(r["threads"].get<int>()))
         << " | " << ms_cell(r["cg_ms"]) << " | " << ms_cell(r["gl_ms"]) << " | " << fmt("%.2f×", lp / cg) << " | "
         << fmt("%.0f", frags / cg / 1000.0) << " | " << fmt("%.0f", frags / lp / 1000.0) << " | "
         << fmt("%.1f", r["cg_first_ms"].get<double>()) << " / " << fmt("%.1f", r["gl_first_ms"].get<double>())
         << " | " << r["diff_cg_gl"]["coverage_differs"].get<uint64_t>() << " | " << diff_cell(r["diff_cg_gl"])
         << " |\n";
    }
  }

  // Thread scaling (largest size, 1 → max threads).
  const auto thread_list = split_ints(o.threads);
  const int big = split_ints(o.sizes).back();
  if (thread_list.size() >= 2) {
    const int t0 = thread_list.front(), t1 = thread_list.back();
    md << "\nThread scaling at " << big << "²: median(" << t0 << " thread) / median(" << t1 << " threads).\n\n";
    md << "| scene | normalize | cgpipe | llvmpipe |\n|---|---|---|---|\n";
    auto find = [&](int t, const std::string& scene, const std::string& norm) -> const json* {
      for (const auto& c : all["children"])
        if (c["driver"] == "llvmpipe" && c["threads"] == t)
          for (const auto& r : c["runs"])
            if (r["scene"] == scene && r["normalize"] == norm && r["size"] == big) return &r;
      return nullptr;
    };
    for (const auto& scene : split(o.scenes))
      for (const auto& norm : split(o.normalize)) {
        const json* a = find(t0, scene, norm);
        const json* b = find(t1, scene, norm);
        if (!a || !b) continue;
        md << "| " << scene << " | " << norm << " | "
           << fmt("%.2f×", (*a)["cg_ms"]["median"].get<double>() / (*b)["cg_ms"]["median"].get<double>()) << " | "
           << fmt("%.2f×", (*a)["gl_ms"]["median"].get<double>() / (*b)["gl_ms"]["median"].get<double>()) << " |\n";
      }
  }

  // cgpipe per-stage profile (FrameStats of one extra frame per configuration).
  md << "\ncgpipe per stage (FrameStats, one extra frame with counters on): ms vertex / setup+bin / raster+shade; "
        "fragments shaded, helper lanes; tiles empty/partial/full.\n\n";
  md << "| scene | normalize | size | threads | frame ms | vertex | setup+bin | raster+shade | fragments | helpers | "
        "tiles e/p/f |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : all["children"]) {
    if (c["driver"] != "llvmpipe") continue;
    for (const auto& r : c["runs"]) {
      const json& s = r["cg_stage"];
      auto num = [&](const char* k) { return s.contains(k) ? s[k].get<double>() : -1.0; };
      md << "| " << r["scene"].get<std::string>() << " | " << r["normalize"].get<std::string>() << " | "
         << r["size"].get<int>() << "² | " << r["threads"].get<int>() << " | "
         << fmt("%.2f", r["cg_stats_frame_ms"].get<double>()) << " | " << fmt("%.2f", num("ms_vertex")) << " | "
         << fmt("%.2f", num("ms_setup_bin")) << " | " << fmt("%.2f", num("ms_raster_shade")) << " | "
         << fmt("%.0f", num("fragments_shaded")) << " | " << fmt("%.0f", num("helper_lanes")) << " | "
         << fmt("%.0f", num("tiles_empty")) << "/" << fmt("%.0f", num("tiles_partial")) << "/"
         << fmt("%.0f", num("tiles_full")) << " |\n";
    }
  }

  // Against softpipe (and determinism across thread counts) from the image dumps.
  if (o.softpipe_size > 0) {
    const int n = o.softpipe_size;
    const size_t bytes = static_cast<size_t>(n) * n * 4;
    md << "\nAgainst softpipe at " << n << "² (coverage from coverage-only renders; colour as above). The check: "
          "cgpipe's differences from llvmpipe are no larger than llvmpipe's own from softpipe.\n\n";
    md << "| scene | normalize | softpipe ms | llvmpipe vs softpipe: coverage px, colour | cgpipe vs softpipe: coverage "
          "px, colour | cgpipe vs llvmpipe: coverage px, colour | llvmpipe t0/t1/t2 identical | cgpipe t0/t1/t2 "
          "identical |\n|---|---|---|---|---|---|---|---|\n";
    const int tref = thread_list.front();
    for (const auto& scene : split(o.scenes))
      for (const auto& norm : split(o.normalize)) {
        auto load = [&](const std::string& who, int t, const char* kind) {
          const fs::path p = dir / image_name(who, t, scene, norm, n, kind);
          return fs::exists(p) ? read_file(p) : std::vector<uint8_t>{};
        };
        auto sp = load("softpipe", 1, "color"), spc = load("softpipe", 1, "cov");
        auto lp = load("llvmpipe", tref, "color"), lpc = load("llvmpipe", tref, "cov");
        auto cg = load("cgpipe", tref, "color"), cgc = load("cgpipe", tref, "cov");
        if (sp.size() != bytes || lp.size() != bytes || cg.size() != bytes) continue;
        const auto msp = lpbench::coverage_mask(spc.data(), n, n), mlp = lpbench::coverage_mask(lpc.data(), n, n),
                   mcg = lpbench::coverage_mask(cgc.data(), n, n);
        const auto d_lp_sp = lpbench::compare(lp.data(), mlp, sp.data(), msp, n, n);
        const auto d_cg_sp = lpbench::compare(cg.data(), mcg, sp.data(), msp, n, n);
        const auto d_cg_lp = lpbench::compare(cg.data(), mcg, lp.data(), mlp, n, n);
        auto identical = [&](const std::string& who) {
          std::string s;
          std::vector<uint8_t> first;
          int seen = 0;
          for (int t : {0, 1, 2}) {
            auto img = load(who, t, "color");
            if (img.empty()) continue;
            if (seen++ == 0) first = img;
            else if (img != first) return std::string("no");
          }
          return seen >= 2 ? std::string("yes (") + std::to_string(seen) + ")" : std::string("n/a");
        };
        double sp_ms = 0;
        for (const auto& c : all["children"])
          if (c["driver"] == "softpipe")
            for (const auto& r : c["runs"])
              if (r["scene"] == scene && r["normalize"] == norm) sp_ms = r["gl_ms"]["median"];
        md << "| " << scene << " | " << norm << " | " << fmt("%.1f", sp_ms) << " | " << d_lp_sp.coverage_differs
           << ", " << diff_cell(to_json(d_lp_sp)) << " | " << d_cg_sp.coverage_differs << ", "
           << diff_cell(to_json(d_cg_sp)) << " | " << d_cg_lp.coverage_differs << ", " << diff_cell(to_json(d_cg_lp))
           << " | " << identical("llvmpipe") << " | " << identical("cgpipe") << " |\n";
        rows.push_back({{"scene", scene}, {"normalize", norm}, {"size", n}, {"llvmpipe_vs_softpipe", to_json(d_lp_sp)},
                        {"cgpipe_vs_softpipe", to_json(d_cg_sp)}, {"cgpipe_vs_llvmpipe", to_json(d_cg_lp)}});
      }
  }
  all["softpipe_comparison"] = rows;
  std::cout << md.str();
  if (!o.json_path.empty()) {
    std::ofstream f(o.json_path);
    f << all.dump(1) << "\n";
  }
  if (o.keep_images.empty()) fs::remove_all(dir);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"cgpipe against Mesa llvmpipe (OSMesa) on the Chapter 8 scenes; Markdown to stdout"};
  app.add_option("--scenes", o.scenes, "comma-separated built-in scenes")->capture_default_str();
  app.add_option("--normalize", o.normalize, "comma-separated: cube, math")->capture_default_str();
  app.add_option("--sizes", o.sizes, "comma-separated square framebuffer sizes")->capture_default_str();
  app.add_option("--threads", o.threads, "thread counts (LP_NUM_THREADS and cgpipe's pool)")->capture_default_str();
  app.add_option("--inline-sizes", o.inline_sizes, "sizes for the inline rows (LP_NUM_THREADS=0; '' for none)")
      ->capture_default_str();
  app.add_option("--frames", o.frames, "timed frames per renderer and configuration")->capture_default_str();
  app.add_option("--warmup", o.warmup, "untimed frames before them")->capture_default_str();
  app.add_option("--softpipe-size", o.softpipe_size, "softpipe reference size (0: skip)")->capture_default_str();
  app.add_option("--softpipe-frames", o.softpipe_frames, "timed softpipe frames")->capture_default_str();
  app.add_option("--image-size", o.image_size, "size whose images are dumped and compared across processes")
      ->capture_default_str();
  app.add_option("--json", o.json_path, "also write every sample and comparison as JSON");
  app.add_option("--keep-images", o.keep_images, "keep the RGBA dumps (raw, bottom-up) in this directory");
  app.add_option("--pin-one-thread", o.pin_cpu,
                 "run the one-thread and inline rows (and softpipe) wholly on this CPU, so that both renderers' "
                 "threads share one core")
      ->check(CLI::Range(0, CPU_SETSIZE - 1));
  app.add_option("--child", o.child_driver)->group("");
  app.add_option("--child-threads", o.child_threads)->group("");
  app.add_option("--child-result", o.child_result)->group("");
  app.add_option("--child-images", o.child_images)->group("");
  app.add_flag("--child-no-cgpipe", o.child_no_cgpipe)->group("");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!o.child_driver.empty()) return run_child(o);
    return run_parent(o, argv[0]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
