#include "programs/profile.h"

#include <linux/perf_event.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "programs/limits.h"
#include "programs/output.h"
#include "programs/stability.h"
#include "textures/image_io.h"
#include "textures/normalizers.h"
#include "textures/sampler.h"

namespace cgprog {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::atomic<bool> g_interrupted{false};

// ---- method specs ---------------------------------------------------------------------------

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string cube_label(const CubeSpec& c) {
  std::string l = "cube:" + std::to_string(c.size) + ":" +
                  std::string(c.sampler.mag_filter == tex::Filter::Nearest ? "nearest" : "linear") + ":" +
                  std::string(tex::to_string(c.format)) + ":" +
                  std::string(c.encoding == tex::CubeEncoding::Toolkit ? "toolkit" : "round") + ":" +
                  std::string(tex::to_string(c.sampler.precision));
  if (c.sampler.seamless) l += ":seamless";
  if (c.renormalize) l += ":renorm";
  return l;
}

MethodSpec math_method(tex::MathNormalize m) {
  MethodSpec s;
  s.cube.method = tex::NormalizeMethod::Math;
  s.cube.math = static_cast<uint8_t>(m);
  s.label = "math:" + std::string(tex::to_string(m));
  return s;
}

MethodSpec parse_one(const std::string& item) {
  const auto parts = split(item, ':');
  tex::MathNormalize m{};
  if (parts.size() == 1 && tex::parse(parts[0], m)) return math_method(m);
  if (parts[0] == "math") {
    if (parts.size() != 2 || !tex::parse(parts[1], m))
      throw SceneError("--methods: unknown math method '" + item +
                       "'; valid: float, reference, rsqrt, rsqrt-newton, bit-trick, half, fixed, none");
    return math_method(m);
  }
  if (parts[0] != "cube")
    throw SceneError("--methods: unknown method '" + item + "'; expected cube:SIZE[:options] or math:NAME");
  MethodSpec s;
  s.cube.method = tex::NormalizeMethod::CubeMap;
  if (parts.size() < 2) throw SceneError("--methods: '" + item + "' needs a face size, e.g. cube:32");
  char* end = nullptr;
  const long size = std::strtol(parts[1].c_str(), &end, 10);
  if (parts[1].empty() || *end != '\0' || size < 1 || size > 4096)
    throw SceneError("--methods: cube face size in '" + item + "' must be 1..4096");
  s.cube.size = static_cast<int>(size);
  for (size_t i = 2; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    tex::Format f{};
    tex::Precision pr{};
    if (p == "nearest" || p == "linear") {
      s.cube.sampler.min_filter = s.cube.sampler.mag_filter = p == "nearest" ? tex::Filter::Nearest : tex::Filter::Linear;
    } else if (p == "toolkit") {
      s.cube.encoding = tex::CubeEncoding::Toolkit;
    } else if (p == "round") {
      s.cube.encoding = tex::CubeEncoding::Nearest;
    } else if (p == "seamless") {
      s.cube.sampler.seamless = true;
    } else if (p == "renorm") {
      s.cube.renormalize = true;
    } else if (tex::parse(p, pr)) {
      s.cube.sampler.precision = pr;
    } else if (tex::parse(p, f) && (f == tex::Format::RGB8 || f == tex::Format::RGB16 || f == tex::Format::RGB32F)) {
      s.cube.format = f;
    } else {
      throw SceneError("--methods: unknown cube option '" + p + "' in '" + item +
                       "'; valid: nearest, linear, rgb8, rgb16, rgb32f, toolkit, round, exact, hardware, "
                       "seamless, renorm");
    }
  }
  if (s.cube.encoding == tex::CubeEncoding::Toolkit && s.cube.format != tex::Format::RGB8)
    s.cube.encoding = tex::CubeEncoding::Nearest;  // the Toolkit formula is defined for bytes only
  s.label = cube_label(s.cube);
  return s;
}

// ---- statistics -----------------------------------------------------------------------------

struct Summary {
  double max = 0, mean = 0, rms = 0, p99 = 0, p999 = 0;
  size_t count = 0, nonfinite = 0;
};

Summary summarize(std::vector<double> v) {
  Summary s;
  std::vector<double> finite;
  finite.reserve(v.size());
  for (double x : v) {
    if (std::isfinite(x)) finite.push_back(x);
    else ++s.nonfinite;
  }
  s.count = finite.size();
  if (finite.empty()) return s;
  double sum = 0, sq = 0;
  for (double x : finite) sum += x, sq += x * x;
  s.mean = sum / finite.size();
  s.rms = std::sqrt(sq / finite.size());
  // Nearest-rank quantiles by selection (the same order statistics a full sort gives, in linear
  // time: sorting the errors of every pixel was a tenth of a profile's run time).
  auto rank = [&](double p) { return std::min(finite.size() - 1, static_cast<size_t>(p * (finite.size() - 1) + 0.5)); };
  const size_t k99 = rank(0.99), k999 = rank(0.999);
  const auto at = [&](size_t k) { return finite.begin() + static_cast<std::ptrdiff_t>(k); };
  std::nth_element(finite.begin(), at(k99), finite.end());
  s.p99 = *at(k99);
  std::nth_element(at(k99), at(k999), finite.end());  // k999 >= k99: in the upper part
  s.p999 = *at(k999);
  s.max = *std::max_element(at(k999), finite.end());
  return s;
}

json to_json(const Summary& s) {
  return {{"max", s.max}, {"mean", s.mean}, {"rms", s.rms}, {"p99", s.p99}, {"p99_9", s.p999},
          {"count", s.count}, {"nonfinite", s.nonfinite}};
}

struct Timing {
  double median = 0, min = 0, max = 0, q1 = 0, q3 = 0;
  int samples = 0;
};
Timing timing_of(std::vector<double> v) {
  Timing t;
  if (v.empty()) return t;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const double pos = p * (v.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    const double f = pos - i;
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
  };
  t.median = q(0.5), t.min = v.front(), t.max = v.back(), t.q1 = q(0.25), t.q3 = q(0.75);
  t.samples = static_cast<int>(v.size());
  return t;
}
json to_json(const Timing& t) {
  return {{"median", t.median}, {"min", t.min}, {"max", t.max}, {"q1", t.q1}, {"q3", t.q3}, {"samples", t.samples}};
}

/// CPU time of the calling thread in nanoseconds. One-thread measurements use it rather than the
/// wall clock: time the thread spends preempted by other processes on a shared machine is left
/// out, which is what makes two runs agree (the all-threads frames must use the wall clock).
double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

// ---- instructions retired -------------------------------------------------------------------

struct InstructionCounter {
  int fd = -1;
  std::string why_not;
  InstructionCounter() {
    perf_event_attr attr{};
    attr.type = PERF_TYPE_HARDWARE;
    attr.size = sizeof(attr);
    attr.config = PERF_COUNT_HW_INSTRUCTIONS;
    attr.disabled = 1;
    attr.exclude_kernel = 1;
    attr.exclude_hv = 1;
    fd = static_cast<int>(syscall(SYS_perf_event_open, &attr, 0, -1, -1, 0));
    if (fd < 0) why_not = std::string("perf_event_open: ") + std::strerror(errno);
  }
  ~InstructionCounter() {
    if (fd >= 0) close(fd);
  }
  InstructionCounter(const InstructionCounter&) = delete;
  InstructionCounter& operator=(const InstructionCounter&) = delete;
  void start() {
    if (fd < 0) return;
    ioctl(fd, PERF_EVENT_IOC_RESET, 0);
    ioctl(fd, PERF_EVENT_IOC_ENABLE, 0);
  }
  long long stop() {
    if (fd < 0) return -1;
    ioctl(fd, PERF_EVENT_IOC_DISABLE, 0);
    long long v = 0;
    if (read(fd, &v, sizeof v) != sizeof v) return -1;
    return v;
  }
};

// ---- helpers --------------------------------------------------------------------------------

void write_text_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw tex::Error("cannot write '" + path.string() + "': cannot create a file in its folder");
    f << text;
    f.flush();
    if (!f) {
      f.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw tex::Error("cannot write '" + path.string() + "': write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw tex::Error("cannot write '" + path.string() + "': " + ec.message());
  }
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += k[v & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += k[v >> 18], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string fmt(double v, int prec = 4) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

std::string safe_name(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
  return s;
}

std::string machine_description() {
  std::ifstream f("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(cgp::default_thread_count()) + " threads, " +
         std::to_string(cg::kNativeLanes) + " SIMD lanes, g++ " + __VERSION__;
}

/// Heat-map colour for an angular error in degrees: log scale 1e-4° (dark blue) .. 10° (yellow).
std::array<uint8_t, 3> heat(double degrees) {
  if (!std::isfinite(degrees)) return {255, 0, 255};
  const double t = std::clamp((std::log10(std::max(degrees, 1e-6)) + 4.0) / 5.0, 0.0, 1.0);
  static const double stops[5][3] = {{13, 8, 135}, {126, 3, 168}, {204, 71, 120}, {248, 149, 64}, {240, 249, 33}};
  const double x = t * 4;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  std::array<uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(stops[i][k] * (1 - f) + stops[i + 1][k] * f + 0.5);
  return c;
}

/// Max-pool a per-pixel value image (row 0 at the bottom) down to at most `limit` pixels a side.
struct Pooled {
  int w = 0, h = 0, factor = 1;
};
Pooled pooled_size(int w, int h, int limit) {
  Pooled p;
  p.factor = std::max(1, (std::max(w, h) + limit - 1) / limit);
  p.w = (w + p.factor - 1) / p.factor;
  p.h = (h + p.factor - 1) / p.factor;
  return p;
}

struct SiteVectors {
  std::string name;
  std::vector<float> x, y, z;   ///< covered pixels only
  std::vector<int> pixel;       ///< pixel index of each vector
};

struct MethodResult {
  MethodSpec method;
  std::vector<Summary> angular, length;  ///< per site
  std::vector<std::string> heatmaps;     ///< per site: image file name under img/
  std::string diff_image;
  double image_max = 0, image_mean = 0, image_share = 0, psnr = INFINITY;
  Timing frame_ns_1, frame_ns_all, normalize_ns;
  /// Whether the row has timing samples (not: errors only, or interrupted before its first).
  bool timed() const { return frame_ns_1.samples > 0; }
  /// The method's time over math:float's, measured alternately in the same run (one thread): the
  /// figure to compare between runs on a shared machine, where absolute times drift with the load.
  Timing frame_ratio_1, normalize_ratio;
  double texels_per_vector = 0, bytes_per_vector = 0, footprint_bytes = 0;
  double instructions_per_vector = -1;
  uint64_t fragments = 0;
  int frames_per_sample_1 = 0, frames_per_sample_all = 0, passes_per_sample = 0;
};

struct SceneResult {
  std::string scene;
  std::vector<std::string> sites;
  uint64_t covered = 0;
  std::vector<MethodResult> methods;
};

tex::SamplerCube sampler_for(const CubeSpec& c, const tex::TextureCube* cube) {
  tex::SamplerCube s;
  s.texture = cube;
  s.state = c.sampler;
  s.method = c.method;
  s.math = c.math;
  s.renormalize = c.renormalize;
  s.unit = 1;
  return s;
}

/// Run the sampler on every vector (batches of 16 lanes, the tail padded) and return expand(result).
void evaluate(const tex::SamplerCube& s, const SiteVectors& v, std::vector<float>& nx, std::vector<float>& ny,
              std::vector<float>& nz) {
  const size_t n = v.x.size();
  nx.resize(n), ny.resize(n), nz.resize(n);
  constexpr int B = 16;
  alignas(64) float x[B], y[B], z[B], out[4 * B];
  for (size_t i = 0; i < n; i += B) {
    const int m = static_cast<int>(std::min<size_t>(B, n - i));
    for (int k = 0; k < B; ++k) {
      const size_t j = i + std::min(k, m - 1);
      x[k] = v.x[j], y[k] = v.y[j], z[k] = v.z[j];
    }
    tex::sampleCube(s, x, y, z, B, out);
    for (int k = 0; k < m; ++k) {
      // expand() exactly as the programs do it: (c - 0.5) * 2 in float.
      nx[i + k] = (out[k] - 0.5f) * 2.0f;
      ny[i + k] = (out[B + k] - 0.5f) * 2.0f;
      nz[i + k] = (out[2 * B + k] - 0.5f) * 2.0f;
    }
  }
}

double angle_deg(double ax, double ay, double az, double bx, double by, double bz) {
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  const double s = std::sqrt(cx * cx + cy * cy + cz * cz), c = ax * bx + ay * by + az * bz;
  return std::atan2(s, c) * (180.0 / M_PI);
}

/// Time one sample of the normalization micro-benchmark, and of frames, aims at.
constexpr double kMicroTargetNs = 10e6;

double frame_ms(const cgp::FrameStats& s) { return s.ms_vertex + s.ms_setup_bin + s.ms_raster_shade; }

}  // namespace

void profile_interrupt() { g_interrupted.store(true); }
bool profile_interrupted() { return g_interrupted.load(); }
void profile_clear_interrupt() { g_interrupted.store(false); }

int frames_per_sample(double frame_ms) {
  if (!(frame_ms > 1e-6)) return 50;  // below the clock's resolution, or not a time
  return static_cast<int>(std::clamp(std::ceil(kMicroTargetNs / (frame_ms * 1e6)), 1.0, 50.0));
}

double all_threads_sample(std::vector<double> frames) { return timing_of(std::move(frames)).median; }

std::vector<MethodSpec> parse_methods(const std::string& list) {
  std::vector<MethodSpec> out;
  for (const auto& item : split(list, ',')) {
    if (item.empty()) continue;
    if (item == "default") {
      for (auto& m : default_methods()) out.push_back(m);
      continue;
    }
    out.push_back(parse_one(item));
  }
  if (out.empty()) throw SceneError("--methods: empty method list");
  return out;
}

std::vector<MethodSpec> default_methods() {
  return parse_methods(
      "cube:32:linear:rgb8:toolkit,cube:32:nearest:rgb8:toolkit,cube:32:linear:rgb8:toolkit:hardware,"
      "cube:32:linear:rgb8:round,cube:32:linear:rgb8:toolkit:renorm,cube:128:linear:rgb8:round,"
      "cube:512:linear:rgb16,math:float,math:reference,math:rsqrt,math:rsqrt-newton,math:bit-trick,math:half,"
      "math:fixed,math:none");
}

std::vector<std::string> profile_sites(const Scene& scene) {
  // The varyings a fragment program passes to texCUBE: in every Chapter 8 program these are its
  // float3 inputs (the light and half-angle vectors); the float2 input is the normal-map texcoord.
  std::vector<std::string> sites;
  const cgp::Explanation e = explain(scene);
  for (const std::string& v : e.varyings) {
    if (v.find(", 3 floats)") == std::string::npos) continue;
    sites.push_back(v.substr(0, v.find(' ')));
  }
  return sites;
}

int run_profile(const ProfileOptions& opt, int* timed_rows_out) {
  if (opt.size < 1 || opt.size > cgp::kMaxFramebufferSize)
    throw SceneError("--size must be 1.." + std::to_string(cgp::kMaxFramebufferSize) + ", got " +
                     std::to_string(opt.size));
  if (opt.repeats < 1 || opt.repeats > 1000) throw SceneError("--repeats must be 1..1000");
  const std::vector<MethodSpec> methods = opt.methods.empty() ? default_methods() : opt.methods;
  std::vector<std::string> scene_names = opt.scenes;
  if (scene_names.empty()) scene_names = builtin_scene_names();

  const fs::path dir = opt.out_dir;
  std::error_code ec;
  const fs::path make = opt.images ? dir / "img" : dir;
  fs::create_directories(make, ec);
  if (ec) throw tex::Error("cannot create output folder '" + make.string() + "': " + ec.message());

  const int all_threads = opt.threads < 0 ? cgp::default_thread_count() : opt.threads;
  // One pool for every all-thread frame of the run (null: "all threads" is one thread): the
  // renderers kept for the timing rounds draw inline for one thread and on this pool for all.
  const std::unique_ptr<cgp::ThreadPool> pool =
      all_threads > 1 ? std::make_unique<cgp::ThreadPool>(all_threads) : nullptr;
  std::vector<SceneResult> results;
  InstructionCounter counter;
  const auto t_start = std::chrono::steady_clock::now();

  // Per method of a scene, what its timing rounds need, kept until the rounds of every scene are
  // done.
  struct Timed {
    std::unique_ptr<tex::TextureCube> cube;  // on the heap: the sampler points at it
    tex::SamplerCube sampler;
    std::unique_ptr<Renderer> renderer;  // inline for one thread, on `pool` for all threads
    int passes = 1, frames_one = 1, frames_all = 1;  // per sample
    std::vector<double> normalize_ns, normalize_ratio, frame_ns_1, frame_ratio_1, frame_ns_all;
  };
  struct SceneTiming {
    std::vector<SiteVectors> vecs;  // the recorded vectors (x, y, z; the pixel indices dropped)
    size_t total = 0;               // recorded vectors over every site
    // The baseline every method's time is also given relative to (measured alternately with it).
    tex::SamplerCube baseline_sampler;
    std::unique_ptr<Renderer> baseline;
    std::vector<Timed> timed;  // timing[k].timed[i] is the timing of results[k].methods[i]
  };
  std::vector<SceneTiming> timing;  // parallel to `results`
  uint64_t timing_bytes = 0;        // what the earlier scenes' timing state holds (estimated)

  for (size_t si = 0; si < scene_names.size() && !g_interrupted; ++si) {
    Scene base = builtin_scene(scene_names[si]);
    base.width = base.height = opt.size;
    std::vector<std::string> sites = profile_sites(base);
    if (sites.empty()) {
      if (!opt.scenes.empty())
        throw SceneError("scene '" + scene_names[si] + "' has no normalization site to profile");
      continue;  // nothing to compare in this scene: leave it out
    }
    SceneResult sr;
    sr.scene = base.name;
    sr.sites = sites;

    // Reference pass: record the vectors at every site, keep the reference image.
    Scene ref_scene = base;
    ref_scene.normalize_cube.method = tex::NormalizeMethod::Reference;
    RenderOptions ro;
    ro.threads = 0;  // drawn on `pool` (inline without one)
    ro.dumps = sites;
    ro.stats = true;
    uint64_t scene_timing_bytes = 0;  // what this scene adds to the timing state
    {
      // What the reference render needs (its dumps included), plus the profile's own per-pixel
      // arrays: the recorded vectors (float) with their double normalization and pixel index, and
      // each method's render, error map and difference image; and the timing state, this scene's
      // and the earlier scenes' (the rounds run once every scene has its errors).
      MemoryEstimate est = estimate_memory(ref_scene, ro, false, false);
      const uint64_t px = static_cast<uint64_t>(ref_scene.width) * static_cast<uint64_t>(ref_scene.height);
      est.items.push_back({"recorded vectors", px * sites.size() * (3 * 4 + 4 + 3 * 8)});
      est.items.push_back({"per-method render and error images", px * (4 + 16 + 4 + 8 + 3)});
      if (opt.timing) {
        // Each method's renderer and cube map, and the recorded vectors, kept for the rounds.
        const uint64_t per_renderer = renderer_memory(base).total();
        uint64_t cubes = 0;
        for (const MethodSpec& m : methods)
          if (m.cube.method == tex::NormalizeMethod::CubeMap)
            cubes += 8ull * static_cast<uint64_t>(m.cube.size) * static_cast<uint64_t>(m.cube.size) *
                     static_cast<uint64_t>(tex::bytes_per_texel(m.cube.format)) + 4ull * 8 * m.cube.size * m.cube.size;
        scene_timing_bytes = (methods.size() + 1) * per_renderer + cubes + px * sites.size() * 3 * 4;
        est.items.push_back({"timing renderers, cube maps and vectors", scene_timing_bytes});
        if (timing_bytes) est.items.push_back({"the earlier scenes' timing state", timing_bytes});
      }
      check_memory(est, opt.max_memory);
    }
    const RenderResult ref = Renderer(ref_scene, ro).render(pool.get());
    const int W = ref.framebuffer.width(), H = ref.framebuffer.height();
    std::vector<SiteVectors> vecs(sites.size());
    for (size_t k = 0; k < sites.size(); ++k) {
      vecs[k].name = sites[k];
      const cgp::DumpBuffers::Buffer* buf = nullptr;
      for (const auto& b : ref.dumps.buffers)
        if (b.name == sites[k]) buf = &b;
      if (!buf || buf->components < 3) throw SceneError("profile: the renderer did not capture '" + sites[k] + "'");
      for (int p = 0; p < W * H; ++p) {
        const float* d = &buf->data[static_cast<size_t>(p) * buf->components];
        if (d[0] == 0.0f && d[1] == 0.0f && d[2] == 0.0f) continue;  // not drawn
        vecs[k].x.push_back(d[0]), vecs[k].y.push_back(d[1]), vecs[k].z.push_back(d[2]);
        vecs[k].pixel.push_back(p);
      }
    }
    sr.covered = vecs[0].x.size();
    SceneTiming sc;
    for (const auto& v : vecs) sc.total += v.x.size();
    const CubeSpec baseline_spec = parse_methods("math:float").front().cube;
    sc.baseline_sampler = sampler_for(baseline_spec, nullptr);
    RenderOptions inline_options;  // every timing renderer: inline, or on `pool` when asked
    inline_options.threads = 0;
    inline_options.stats = true;
    if (opt.timing) {
      Scene baseline_scene = base;
      baseline_scene.normalize_cube = baseline_spec;
      sc.baseline = std::make_unique<Renderer>(baseline_scene, inline_options);
    }
    // The double-precision normalization of each recorded vector.
    std::vector<std::vector<std::array<double, 3>>> exact(sites.size());
    for (size_t k = 0; k < sites.size(); ++k)
      for (size_t i = 0; i < vecs[k].x.size(); ++i) {
        const double x = vecs[k].x[i], y = vecs[k].y[i], z = vecs[k].z[i];
        const double l = std::sqrt(x * x + y * y + z * z);
        exact[k].push_back({x / l, y / l, z / l});
      }

    sc.timed.reserve(methods.size());
    for (size_t mi = 0; mi < methods.size() && !g_interrupted; ++mi) {
      const MethodSpec& m = methods[mi];
      if (opt.progress) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        std::fprintf(stderr, "\rprofile: %s [%zu/%zu] %-44s %6.1f s", sr.scene.c_str(), mi + 1, methods.size(),
                     m.label.c_str(), el);
        std::fflush(stderr);
      }
      MethodResult mr;
      mr.method = m;
      Timed tm;
      if (m.cube.method == tex::NormalizeMethod::CubeMap)
        tm.cube = std::make_unique<tex::TextureCube>(
            tex::make_normalization_cube(m.cube.size, m.cube.format, m.cube.encoding, m.cube.mipmaps));
      tm.sampler = sampler_for(m.cube, tm.cube.get());
      const tex::SamplerCube& sampler = tm.sampler;
      if (m.cube.method == tex::NormalizeMethod::CubeMap)
        mr.footprint_bytes = 6.0 * m.cube.size * m.cube.size * tex::bytes_per_texel(m.cube.format);

      // Errors per site, on exactly the recorded vectors.
      std::vector<float> nx, ny, nz;
      for (size_t k = 0; k < sites.size(); ++k) {
        evaluate(sampler, vecs[k], nx, ny, nz);
        std::vector<double> ang(nx.size()), len(nx.size());
        std::vector<double> pixel_err(static_cast<size_t>(W) * H, -1.0);
        for (size_t i = 0; i < nx.size(); ++i) {
          const auto& r = exact[k][i];
          ang[i] = angle_deg(nx[i], ny[i], nz[i], r[0], r[1], r[2]);
          len[i] = std::sqrt(double(nx[i]) * nx[i] + double(ny[i]) * ny[i] + double(nz[i]) * nz[i]) - 1.0;
          pixel_err[vecs[k].pixel[i]] = ang[i];
        }
        for (double& l : len) l = std::fabs(l);
        mr.angular.push_back(summarize(ang));
        mr.length.push_back(summarize(len));
        // Heat map, max-pooled to at most 256 pixels a side.
        const Pooled p = pooled_size(W, H, 256);
        std::vector<uint8_t> img(static_cast<size_t>(p.w) * p.h * 3, 40);
        for (int y = 0; y < p.h; ++y)
          for (int x = 0; x < p.w; ++x) {
            double e = -1;
            for (int yy = y * p.factor; yy < std::min(H, (y + 1) * p.factor); ++yy)
              for (int xx = x * p.factor; xx < std::min(W, (x + 1) * p.factor); ++xx) {
                const double v = pixel_err[static_cast<size_t>(yy) * W + xx];
                if (!std::isfinite(v)) e = INFINITY;
                else if (v > e) e = v;
              }
            if (e < 0) continue;
            const auto c = heat(e);
            std::copy(c.begin(), c.end(), &img[(static_cast<size_t>(y) * p.w + x) * 3]);
          }
        const std::string file = opt.images ? safe_name(sr.scene + "_" + m.label + "_" + sites[k]) + ".png" : "";
        if (opt.images) tex::write_png8((dir / "img" / file).string(), p.w, p.h, 3, img.data(), true);
        mr.heatmaps.push_back(file);
      }

      // Texels fetched per vector, and instructions per vector where the machine counts them.
      {
        cgp::TextureCounters before = cgp::thread_texture_counters();
        for (size_t k = 0; k < sites.size(); ++k) evaluate(sampler, vecs[k], nx, ny, nz);
        const cgp::TextureCounters after = cgp::thread_texture_counters();
        const double texels = static_cast<double>(after.texels[1] - before.texels[1]);
        mr.texels_per_vector = sc.total ? texels / sc.total : 0;
        mr.bytes_per_vector = m.cube.method == tex::NormalizeMethod::CubeMap
                                  ? mr.texels_per_vector * tex::bytes_per_texel(m.cube.format)
                                  : 0.0;
        if (opt.timing) {
          counter.start();
          for (size_t k = 0; k < sites.size(); ++k) evaluate(sampler, vecs[k], nx, ny, nz);
          const long long ins = counter.stop();
          if (ins >= 0 && sc.total) mr.instructions_per_vector = static_cast<double>(ins) / sc.total;
        }
      }

      // Whole frames: the image against the reference. The renderer prepares its textures and
      // geometry once; the timed renders (in the rounds below) are the draws alone.
      Scene s = base;
      s.normalize_cube = m.cube;
      auto renderer = std::make_unique<Renderer>(s, inline_options);
      const RenderResult rr = renderer->render(pool.get());
      mr.fragments = rr.stats.fragments_shaded;
      {
        const std::vector<uint8_t> ai = rr.framebuffer.rgba8_image(), bi = ref.framebuffer.rgba8_image();
        const uint8_t* a = ai.data();
        const uint8_t* b = bi.data();
        double sum = 0, sq = 0;
        int mx = 0;
        size_t differ = 0;
        const Pooled p = pooled_size(W, H, 256);
        std::vector<uint8_t> img(static_cast<size_t>(p.w) * p.h * 3, 0);
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            const size_t i = static_cast<size_t>(y) * W + x;
            int pm = 0;
            for (int c = 0; c < 3; ++c) {
              const int d = std::abs(int(a[i * 4 + c]) - int(b[i * 4 + c]));
              sq += double(d) * d;
              pm = std::max(pm, d);
              uint8_t& o = img[(static_cast<size_t>(y / p.factor) * p.w + x / p.factor) * 3 + c];
              o = static_cast<uint8_t>(std::max<int>(o, std::min(255, d * 16)));
            }
            sum += pm;
            mx = std::max(mx, pm);
            if (pm) ++differ;
          }
        mr.image_max = mx;
        mr.image_mean = sum / (double(W) * H);
        mr.image_share = double(differ) / (double(W) * H);
        const double mse = sq / (3.0 * W * H);
        mr.psnr = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : INFINITY;
        if (opt.images) {
          mr.diff_image = safe_name(sr.scene + "_" + m.label) + "_diff.png";
          tex::write_png8((dir / "img" / mr.diff_image).string(), p.w, p.h, 3, img.data(), true);
        }
      }
      if (opt.timing) tm.renderer = std::move(renderer);
      sc.timed.push_back(std::move(tm));
      sr.methods.push_back(std::move(mr));
      if (opt.after_method_errors) opt.after_method_errors(sr.scene, mi);
    }
    // Interrupted, the methods done so far keep their error figures (as rows without timing).
    if (sr.methods.empty()) continue;
    if (opt.timing) {
      for (auto& v : vecs) std::vector<int>().swap(v.pixel);  // the rounds need the vectors alone
      sc.vecs = std::move(vecs);
      timing_bytes += scene_timing_bytes;
    } else {
      sc = SceneTiming{};  // no rounds: nothing to keep (the cube maps go)
    }
    results.push_back(std::move(sr));
    timing.push_back(std::move(sc));
  }

  // Timing, in rounds over the whole run: each round takes one sample of every figure of every
  // method of every scene (scenes and methods in an order rotated by one per round), so that a
  // method's samples are spread over the whole timing phase rather than taken together, and a
  // change of the machine's speed during the run meets every scene and method alike (with
  // rounds per scene, a slow phase of the host during one scene moved all of its rows). A row is
  // timed once it has a sample.
  if (opt.timing && !g_interrupted && !timing.empty()) {
    std::vector<float> nx, ny, nz;
    // One pass: every site's vectors once, in thread CPU time. A micro-benchmark sample is
    // `passes` of them, enough for about 10 ms, so that the clock's resolution and one
    // interruption do not matter; math:float passes alternate with them for the ratio.
    auto pass = [&](const SceneTiming& sc, const tex::SamplerCube& smp) {
      const double t0 = thread_cpu_ns();
      for (const SiteVectors& v : sc.vecs) evaluate(smp, v, nx, ny, nz);
      return thread_cpu_ns() - t0;
    };
    // Warm-up (caches, the first frame's page faults), each method's number of passes and frames.
    for (SceneTiming& sc : timing) {
      for (Timed& t : sc.timed) {
        const double once = std::max(1.0, pass(sc, t.sampler));
        t.passes = static_cast<int>(std::clamp(std::ceil(kMicroTargetNs / once), 1.0, 1000.0));
        t.frames_one = frames_per_sample(t.renderer->render(nullptr).stats.ms_caller_cpu);
        if (pool) t.frames_all = frames_per_sample(frame_ms(t.renderer->render(pool.get()).stats));
      }
      (void)pass(sc, sc.baseline_sampler);
      (void)sc.baseline->render(nullptr);
    }
    for (int r = 0; r < opt.repeats && !g_interrupted; ++r) {
      for (size_t i = 0; i < timing.size() && !g_interrupted; ++i) {
        const size_t si = (i + static_cast<size_t>(r)) % timing.size();
        SceneTiming& sc = timing[si];
        if (opt.progress) {
          const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
          std::fprintf(stderr, "\rprofile: timing round %d/%d, %-30s %6.1f s", r + 1, opt.repeats,
                       results[si].scene.c_str(), el);
          std::fflush(stderr);
        }
        const double per_vector = static_cast<double>(std::max<size_t>(1, sc.total));
        for (size_t k = 0; k < sc.timed.size() && !g_interrupted; ++k) {
          Timed& t = sc.timed[(k + static_cast<size_t>(r)) % sc.timed.size()];
          // The method and math:float alternate pass by pass, so that a change of the machine's
          // speed within the sample meets both alike.
          double a = 0, b = 0;
          for (int p = 0; p < t.passes; ++p) a += pass(sc, t.sampler), b += pass(sc, sc.baseline_sampler);
          t.normalize_ns.push_back(a / (static_cast<double>(t.passes) * per_vector));
          t.normalize_ratio.push_back(a / std::max(1.0, b));
          // One thread (inline): the draw's CPU time (see thread_cpu_ns), alternating with a
          // math:float frame for the ratio; a sample is the mean of `frames_one` frames. All
          // threads: the pipeline's wall-clock stage times, and a sample is the median of
          // `frames_all` frames. Wall-clock time counts every frame in which another process took
          // one of the pool's CPUs: in one default profile on the shared 2-core machine, 41 of 285
          // all-thread samples had a mean more than 5 % above their median (bench/README.md,
          // 2026-12-24). The median leaves such frames out.
          double one_ms = 0, base_ms = 0;
          uint64_t frags = 0;
          for (int f = 0; f < t.frames_one; ++f) {
            const cgp::FrameStats one = t.renderer->render(nullptr).stats;
            one_ms += one.ms_caller_cpu;
            frags += one.fragments_shaded;
            base_ms += sc.baseline->render(nullptr).stats.ms_caller_cpu;
          }
          t.frame_ns_1.push_back(one_ms * 1e6 / static_cast<double>(std::max<uint64_t>(1, frags)));
          t.frame_ratio_1.push_back(one_ms / std::max(1e-9, base_ms));
          if (pool) {
            std::vector<double> all_ns;  // per fragment, one entry per frame
            for (int f = 0; f < t.frames_all; ++f) {
              const cgp::FrameStats all = t.renderer->render(pool.get()).stats;
              all_ns.push_back(frame_ms(all) * 1e6 / static_cast<double>(std::max<uint64_t>(1, all.fragments_shaded)));
            }
            t.frame_ns_all.push_back(all_threads_sample(std::move(all_ns)));
          }
        }
      }
      if (opt.after_round && !g_interrupted) opt.after_round(r);
    }
  }
  // The timing figures of every row that has a sample. Interrupted before a method's first sample,
  // its row keeps its error figures and has no timing (timed() false).
  int rows = 0, timed_rows = 0;
  if (opt.timing) {
    for (size_t si = 0; si < results.size(); ++si) {
      SceneResult& sr = results[si];
      const SceneTiming& sc = timing[si];
      for (size_t k = 0; k < sc.timed.size(); ++k) {
        const Timed& t = sc.timed[k];
        if (t.frame_ns_1.empty()) continue;
        MethodResult& mr = sr.methods[k];
        ++timed_rows;
        mr.normalize_ns = timing_of(t.normalize_ns);
        mr.normalize_ratio = timing_of(t.normalize_ratio);
        mr.frame_ns_1 = timing_of(t.frame_ns_1);
        mr.frame_ratio_1 = timing_of(t.frame_ratio_1);
        mr.frame_ns_all = pool ? timing_of(t.frame_ns_all) : mr.frame_ns_1;
        mr.frames_per_sample_1 = t.frames_one;
        mr.frames_per_sample_all = pool ? t.frames_all : t.frames_one;
        mr.passes_per_sample = t.passes;
      }
    }
  }
  timing.clear();
  for (const SceneResult& sr : results) rows += static_cast<int>(sr.methods.size());
  if (opt.progress) std::fprintf(stderr, "\n");
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  // ---- JSON and CSV ---------------------------------------------------------------------------
  json j;
  j["machine"] = machine_description();
  j["size"] = opt.size;
  j["repeats"] = opt.repeats;
  j["threads_all"] = all_threads;
  j["elapsed_s"] = elapsed;
  j["interrupted"] = g_interrupted.load();
  j["rows"] = rows;
  j["timed_rows"] = timed_rows;
  j["instructions"] = counter.fd >= 0 ? "perf_event_open: instructions retired, user space"
                                      : "unavailable (" + counter.why_not + ")";
  j["frame_time"] =
      "per fragment shaded: one thread, the CPU time of the draw (inline on the calling thread), a sample the mean "
      "of its frames; all threads, the vertex + setup/bin + raster/shade wall-clock stage times, a sample the median "
      "of its frames. Ratios: the method's one-thread frame "
      "(and normalization) time over math:float's, measured alternately in the same run. Once every scene has its "
      "error figures, the timing runs in rounds of one sample of every method of every scene (scenes and methods in "
      "an order rotated each round)";
  std::ostringstream csv;
  csv << "scene,method,site,angle_max_deg,angle_mean_deg,angle_rms_deg,angle_p99_deg,angle_p99_9_deg,"
         "length_err_max,length_err_mean,nonfinite,image_max_levels,image_mean_levels,image_share_differ,psnr_db,"
         "frame_ns_per_frag_1t,frame_ns_per_frag_all,normalize_ns_per_vec,texels_per_vec,bytes_per_vec,"
         "instructions_per_vec,frame_ratio_1t,normalize_ratio\n";
  for (const auto& sr : results) {
    json js;
    js["scene"] = sr.scene;
    js["sites"] = sr.sites;
    js["covered_pixels"] = sr.covered;
    for (const auto& mr : sr.methods) {
      // A row without timing (interrupted before its first sample, or errors only): its timing
      // fields are empty in the CSV and null in the JSON.
      const auto timed = [&](const Timing& t) { return mr.timed() ? fmt(t.median, 6) : std::string(); };
      const auto timed_json = [&](const Timing& t) { return mr.timed() ? to_json(t) : json(nullptr); };
      json jm;
      jm["method"] = mr.method.label;
      jm["timed"] = mr.timed();
      for (size_t k = 0; k < sr.sites.size(); ++k) {
        jm["sites"][sr.sites[k]] = {{"angular_error_deg", to_json(mr.angular[k])},
                                    {"length_error", to_json(mr.length[k])},
                                    {"heatmap", mr.heatmaps[k].empty() ? json() : json("img/" + mr.heatmaps[k])}};
        csv << sr.scene << ',' << mr.method.label << ',' << sr.sites[k] << ',' << fmt(mr.angular[k].max, 9) << ','
            << fmt(mr.angular[k].mean, 9) << ',' << fmt(mr.angular[k].rms, 9) << ',' << fmt(mr.angular[k].p99, 9)
            << ',' << fmt(mr.angular[k].p999, 9) << ',' << fmt(mr.length[k].max, 9) << ','
            << fmt(mr.length[k].mean, 9) << ',' << mr.angular[k].nonfinite << ',' << mr.image_max << ','
            << fmt(mr.image_mean, 9) << ',' << fmt(mr.image_share, 9) << ',' << fmt(mr.psnr, 9) << ','
            << timed(mr.frame_ns_1) << ',' << timed(mr.frame_ns_all) << ',' << timed(mr.normalize_ns) << ','
            << fmt(mr.texels_per_vector, 6) << ',' << fmt(mr.bytes_per_vector, 6) << ','
            << (mr.instructions_per_vector >= 0 ? fmt(mr.instructions_per_vector, 6) : std::string()) << ','
            << timed(mr.frame_ratio_1) << ','
            << timed(mr.normalize_ratio) << '\n';
      }
      jm["image"] = {{"max_levels", mr.image_max}, {"mean_levels", mr.image_mean},
                     {"share_differ", mr.image_share}, {"psnr_db", std::isfinite(mr.psnr) ? json(mr.psnr) : json("inf")},
                     {"diff_image", mr.diff_image.empty() ? json() : json("img/" + mr.diff_image)}};
      jm["frame_ns_per_fragment"] = {{"threads_1", timed_json(mr.frame_ns_1)},
                                     {"threads_all", timed_json(mr.frame_ns_all)}};
      jm["normalize_ns_per_vector"] = timed_json(mr.normalize_ns);
      jm["per_sample"] = mr.timed() ? json{{"frames_threads_1", mr.frames_per_sample_1},
                                         {"frames_threads_all", mr.frames_per_sample_all},
                                         {"normalize_passes", mr.passes_per_sample}}
                                  : json(nullptr);
      jm["ratio_to_math_float"] = {{"frame_threads_1", timed_json(mr.frame_ratio_1)},
                                   {"normalize", timed_json(mr.normalize_ratio)}};
      jm["texels_per_vector"] = mr.texels_per_vector;
      jm["bytes_per_vector"] = mr.bytes_per_vector;
      jm["texture_footprint_bytes"] = mr.footprint_bytes;
      jm["instructions_per_vector"] = mr.instructions_per_vector >= 0 ? json(mr.instructions_per_vector) : json(nullptr);
      jm["fragments_shaded"] = mr.fragments;
      js["methods"].push_back(jm);
    }
    j["scenes"].push_back(js);
  }
  write_text_atomic(dir / "profile.json", j.dump(2) + "\n");
  write_text_atomic(dir / "profile.csv", csv.str());

  // ---- HTML ---------------------------------------------------------------------------------
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>cgpipe normalization profile</title>\n"
       "<style>body{font:14px system-ui,sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}td.l{text-align:left}"
       ".pareto{font-weight:bold}figure{display:inline-block;margin:4px;text-align:center;font-size:11px}"
       "img{image-rendering:pixelated;width:192px;height:192px;border:1px solid #999}</style></head><body>\n"
       "<h1>Normalization cube map vs math normalize</h1>\n<p>Machine: "
    << html_escape(machine_description()) << ". Framebuffer " << opt.size << "&times;" << opt.size << ", "
    << opt.repeats << " repeats, all threads = " << all_threads << ". Instructions: "
    << html_escape(j["instructions"].get<std::string>()) << ". Took " << fmt(elapsed, 3) << " s"
    << (g_interrupted ? " (interrupted: partial results)" : "") << ".";
  if (timed_rows < rows)
    h << " " << rows - timed_rows << " of " << rows << " rows have no timing ("
      << (opt.timing ? "interrupted before their first sample" : "errors only") << "): their error figures are "
      << "complete, their time cells say &ldquo;not timed&rdquo; and they are left off the plots.";
  h << "</p>\n"
    << "<p>Angular error: degrees between expand(texCUBE(v)) as the program sees it and the double-precision "
       "normalize(v), over every covered pixel's interpolated vector. Frame time: ns per fragment shaded "
       "(median [min&ndash;max]). Image: 8-bit levels against the render with the reference normalization.</p>\n";
  int plot_id = 0;
  for (const auto& sr : results) {
    h << "<h2>" << html_escape(sr.scene) << "</h2>\n<p>" << sr.covered << " covered pixels; sites: ";
    for (const auto& s : sr.sites) h << "<code>" << html_escape(s) << "</code> ";
    h << "</p>\n";
    // Pareto front on (frame time all threads, largest mean angular error over the sites), among
    // the timed rows (a row without timing has no place on the time axis).
    const size_t n = sr.methods.size();
    std::vector<double> tx(n), ey(n);
    for (size_t i = 0; i < n; ++i) {
      tx[i] = sr.methods[i].frame_ns_all.median;
      double e = 0;
      for (const auto& a : sr.methods[i].angular) e = std::max(e, a.mean);
      ey[i] = e;
    }
    const auto on_plot = [&](size_t i) { return sr.methods[i].timed(); };
    // "math:none" leaves the length wrong: its direction is exact, but it is no normalization, so it
    // is drawn as the floor and kept off the front.
    std::vector<bool> pareto(n, true);
    for (size_t i = 0; i < n; ++i)
      if (sr.methods[i].method.label == "math:none" || !on_plot(i)) pareto[i] = false;
    for (size_t i = 0; i < n; ++i)
      for (size_t k = 0; k < n; ++k)
        if (k != i && on_plot(k) && sr.methods[k].method.label != "math:none" && tx[k] <= tx[i] && ey[k] <= ey[i] &&
            (tx[k] < tx[i] || ey[k] < ey[i]))
          pareto[i] = false;
    const bool plot = std::any_of(sr.methods.begin(), sr.methods.end(), [](const MethodResult& m) { return m.timed(); });
    if (!plot) h << "<p>No row of this scene was timed, so there is no plot of error against time.</p>\n";
    const int this_plot = plot_id;
    if (plot) {
      // SVG scatter: x = time (linear), y = log10 error.
      const double W = 640, H = 360, L = 60, R = 20, T = 20, B = 40;
      double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
      for (size_t i = 0; i < n; ++i) {
        if (!on_plot(i)) continue;
        xmin = std::min(xmin, tx[i]), xmax = std::max(xmax, tx[i]);
        const double ly = std::log10(std::max(ey[i], 1e-9));
        ymin = std::min(ymin, ly), ymax = std::max(ymax, ly);
      }
      if (!(xmax > xmin)) xmax = xmin + 1;
      ymin = std::floor(ymin), ymax = std::ceil(ymax);
      if (!(ymax > ymin)) ymax = ymin + 1;
      auto px = [&](double x) { return L + (x - xmin) / (xmax - xmin) * (W - L - R); };
      auto py = [&](double e) { return T + (ymax - std::log10(std::max(e, 1e-9))) / (ymax - ymin) * (H - T - B); };
      h << "<svg id=\"plot" << plot_id++ << "\" class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W
        << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << ' ' << H << "\">\n<rect x=\"" << L << "\" y=\"" << T
        << "\" width=\"" << W - L - R << "\" height=\"" << H - T - B << "\" fill=\"#fafafa\" stroke=\"#999\"/>\n";
      for (double e = ymin; e <= ymax; e += 1)
        h << "<text x=\"" << L - 6 << "\" y=\"" << py(std::pow(10, e)) + 4
          << "\" font-size=\"11\" text-anchor=\"end\">1e" << static_cast<int>(e) << "&#176;</text>\n";
      h << "<text x=\"" << (W + L) / 2 << "\" y=\"" << H - 8 << "\" font-size=\"12\" text-anchor=\"middle\">"
        << "frame time, ns per fragment (all threads): " << fmt(xmin) << " &#8211; " << fmt(xmax) << "</text>\n";
      h << "<text x=\"14\" y=\"" << (H - B + T) / 2 << "\" font-size=\"12\" transform=\"rotate(-90 14 "
        << (H - B + T) / 2 << ")\" text-anchor=\"middle\">mean angular error (log)</text>\n";
      std::vector<size_t> front;
      for (size_t i = 0; i < n; ++i)
        if (pareto[i]) front.push_back(i);
      std::sort(front.begin(), front.end(), [&](size_t a, size_t b) { return tx[a] < tx[b]; });
      h << "<polyline class=\"pareto-front\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.5\" points=\"";
      for (size_t i : front) h << px(tx[i]) << ',' << py(ey[i]) << ' ';
      h << "\"/>\n";
      for (size_t i = 0; i < n; ++i) {
        if (!on_plot(i)) continue;
        const std::string label = html_escape(sr.methods[i].method.label);
        h << "<circle class=\"point\" cx=\"" << px(tx[i]) << "\" cy=\"" << py(ey[i]) << "\" r=\"4\" fill=\""
          << (pareto[i] ? "#d62728" : "#1f77b4") << "\"><title>" << label << ": " << fmt(ey[i]) << "&#176;, "
          << fmt(tx[i]) << " ns</title></circle>\n<text x=\"" << px(tx[i]) + 6 << "\" y=\"" << py(ey[i]) - 4
          << "\" font-size=\"9\">" << label << "</text>\n";
      }
      h << "</svg>\n";
    }
    // Table (data-plot: the id of its plot, when it has one).
    h << "<table class=\"results\"";
    if (plot) h << " data-plot=\"plot" << this_plot << "\"";
    h << "><tr><th>method</th>";
    for (const auto& s : sr.sites)
      h << "<th>" << html_escape(s) << "<br>max&#176;</th><th>mean&#176;</th><th>RMS&#176;</th><th>p99&#176;</th><th>"
           "p99.9&#176;</th><th>|len&minus;1| max</th>";
    h << "<th>image max</th><th>mean</th><th>differ</th><th>PSNR dB</th><th>frame ns/frag 1 thread</th><th>all "
         "threads</th><th>normalize ns/vec</th><th>frame &times; math:float</th><th>normalize &times; math:float</th><th>texels/vec</th><th>bytes/vec</th><th>instr/vec</th></tr>\n";
    for (size_t i = 0; i < n; ++i) {
      const auto& mr = sr.methods[i];
      h << "<tr><td class=\"l" << (pareto[i] ? " pareto" : "") << "\">" << html_escape(mr.method.label)
        << (pareto[i] ? " &#9733;" : "") << "</td>";
      for (size_t k = 0; k < sr.sites.size(); ++k)
        h << "<td>" << fmt(mr.angular[k].max) << "</td><td>" << fmt(mr.angular[k].mean) << "</td><td>"
          << fmt(mr.angular[k].rms) << "</td><td>" << fmt(mr.angular[k].p99) << "</td><td>" << fmt(mr.angular[k].p999)
          << "</td><td>" << fmt(mr.length[k].max) << "</td>";
      auto t = [&](const Timing& tm) {
        if (!mr.timed()) return std::string("not timed");
        return fmt(tm.median, 3) + " [" + fmt(tm.min, 3) + "&ndash;" + fmt(tm.max, 3) + "]";
      };
      h << "<td>" << mr.image_max << "</td><td>" << fmt(mr.image_mean, 3) << "</td><td>"
        << fmt(100 * mr.image_share, 3) << "%</td><td>" << fmt(mr.psnr, 4) << "</td><td>" << t(mr.frame_ns_1)
        << "</td><td>" << t(mr.frame_ns_all) << "</td><td>" << t(mr.normalize_ns) << "</td><td>"
        << t(mr.frame_ratio_1) << "</td><td>" << t(mr.normalize_ratio) << "</td><td>"
        << fmt(mr.texels_per_vector, 3) << "</td><td>" << fmt(mr.bytes_per_vector, 3) << "</td><td>"
        << (mr.instructions_per_vector >= 0 ? fmt(mr.instructions_per_vector, 4) : "n/a") << "</td></tr>\n";
    }
    h << "</table>\n";
    if (!opt.images) {
      h << "<p>Heat maps and difference images were not written (--no-images).</p>\n";
      continue;
    }
    h << "<details><summary>Error heat maps (angular error per pixel, log scale 1e-4&#176; blue &#8594; "
         "10&#176; yellow, max-pooled) and colour difference against the reference (&times;16)</summary>\n";
    for (const auto& mr : sr.methods) {
      h << "<div>";
      for (size_t k = 0; k < sr.sites.size(); ++k)
        h << "<figure><img alt=\"" << html_escape(mr.method.label + " " + sr.sites[k]) << "\" src=\"data:image/png;base64,"
          << base64(read_file(dir / "img" / mr.heatmaps[k])) << "\"><figcaption>" << html_escape(mr.method.label)
          << "<br>" << html_escape(sr.sites[k]) << "</figcaption></figure>";
      h << "<figure><img alt=\"" << html_escape(mr.method.label) << " difference\" src=\"data:image/png;base64,"
        << base64(read_file(dir / "img" / mr.diff_image)) << "\"><figcaption>" << html_escape(mr.method.label)
        << "<br>colour difference</figcaption></figure></div>\n";
    }
    h << "</details>\n";
  }
  h << stability_html_section(run_stability());  // issue #7: the stability catalogue (programs/stability.h)
  h << "<script>\n// Self-check for headless browsers: the report is complete when every plot has points and\n"
       "// every table has rows, and the plot it names.\n(function(){var plots=document.querySelectorAll('svg.plot');"
       "var tables=document.querySelectorAll('table.results');var ok=tables.length>0;var named=0;"
       "plots.forEach(function(p){if(!p.querySelector('circle.point'))ok=false;});"
       "tables.forEach(function(t){if(t.rows.length<2)ok=false;var id=t.getAttribute('data-plot');"
       "if(id){++named;var p=document.getElementById(id);if(!p||!p.querySelector('circle.point'))ok=false;}});"
       "if(named!=plots.length)ok=false;"
       "document.body.setAttribute('data-report-ok',ok?'yes':'no');})();\n</script>\n</body></html>\n";
  write_text_atomic(dir / "index.html", h.str());
  if (timed_rows_out) *timed_rows_out = timed_rows;
  return rows;
}

namespace {
void on_profile_sigint(int) { profile_interrupt(); }
}  // namespace

void add_profile_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("profile", "Normalization cube map vs math normalize: error against run time");
  auto opt = std::make_shared<ProfileOptions>();
  auto methods = std::make_shared<std::string>("default");
  cmd->add_option("scenes", opt->scenes, "Scenes to profile (default: every built-in scene with a texCUBE site)");
  cmd->add_option("--size", opt->size, "Framebuffer width = height")->check(CLI::Range(1, cgp::kMaxFramebufferSize));
  cmd->add_option("--methods", *methods, "Comma-separated methods, or 'default' (see programs/CLI.md)");
  cmd->add_option("--repeats", opt->repeats, "Timed frames per method and thread count")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", opt->threads, "Thread count for the 'all threads' timings (-1: every core)");
  cmd->add_option("-o,--output", opt->out_dir, "Output folder (profile.json, profile.csv, index.html)");
  cmd->add_flag("!--no-images", opt->images, "Write no heat maps or difference images (JSON, CSV and HTML only)");
  auto max_memory = std::make_shared<std::string>();
  cmd->add_option("--max-memory", *max_memory,
                  "Refuse a scene estimated to need more: 8G, 512M, 0 = no limit (default min(8G, 3/4 of RAM))");
  cmd->callback([opt, methods, max_memory] {
    ProfileOptions o = *opt;
    o.max_memory = default_memory_limit();
    if (!max_memory->empty() && !parse_byte_size(*max_memory, o.max_memory))
      throw CLI::ValidationError("--max-memory",
                                 "expected a size such as 8G, 512M or 0 (no limit), got '" + *max_memory + "'");
    o.methods = parse_methods(*methods);
    o.progress = isatty(2);
    for (const auto& s : o.scenes) builtin_scene(s);  // unknown names: an error listing the valid ones
    auto previous = std::signal(SIGINT, on_profile_sigint);
    int timed = 0;
    const int rows = run_profile(o, &timed);
    std::signal(SIGINT, previous);
    std::printf("profile: %d rows (%d timed) written to %s/index.html (and profile.json, profile.csv)\n", rows,
                timed, o.out_dir.c_str());
    if (g_interrupted)
      throw CLI::RuntimeError("profile: interrupted; the error figures done so far, and the timing of the rows with "
                              "a sample, were written", 130);
  });
}

}  // namespace cgprog
