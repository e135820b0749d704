// `cgpipe profile`: the normalization cube map against math normalize — error against run time,
// measured exactly on the same fragments.
//
// For each scene, one reference pass (NormalizeMethod::Reference) records, per normalization site
// (each varying a fragment program feeds to texCUBE), the interpolated vector of every covered
// pixel. Every method is then evaluated on exactly those vectors through the real sampler code
// (tex::sampleCube, so cube maps are filtered as in a render) and compared with the double-precision
// normalization of the same vectors: angular error (max, mean, RMS, p99, p99.9) and length error.
// The scene is rendered with each method and compared with the reference render (8-bit levels,
// PSNR). Run time is the frame time per fragment (median and spread over repeats, one thread and
// all threads) and a micro-benchmark of the normalization alone on the recorded vectors, taken once
// every scene has its errors, in rounds of one sample of every method of every scene.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "programs/scene.h"

namespace CLI {
class App;
}

namespace cgprog {

/// One normalization method under test: a cube map configuration or a math method.
struct MethodSpec {
  std::string label;  ///< as given or as printed: "cube:32:linear:rgb8:toolkit:exact", "math:half"
  CubeSpec cube;      ///< method == CubeMap for cube maps; Math/Reference/None otherwise
};
/// Parse a method list: "default", or comma-separated items
///   cube:SIZE[:nearest|linear][:rgb8|rgb16|rgb32f][:toolkit|round][:exact|hardware][:seamless][:renorm]
///   math:float|reference|rsqrt|rsqrt-newton|bit-trick|half|fixed|none   (or the bare math name)
/// Throws SceneError naming the bad item.
std::vector<MethodSpec> parse_methods(const std::string& list);
/// The default set: the Toolkit's 32² RGB8 cube (linear and nearest), larger and 16-bit cubes, and
/// every math method.
std::vector<MethodSpec> default_methods();

struct ProfileOptions {
  std::vector<std::string> scenes;  ///< empty: every built-in scene with a normalization site
  int size = 1024;                  ///< framebuffer width = height
  std::vector<MethodSpec> methods;  ///< empty: default_methods()
  int repeats = 3;                  ///< timed frames per method and thread count (median, min, max)
  int threads = -1;                 ///< "all threads" count; -1: every core
  std::string out_dir = "cgpipe-profile";
  bool progress = false;            ///< progress lines on stderr
  bool timing = true;               ///< false: errors only (tests)
  bool images = true;               ///< false: no heat maps or difference images (--no-images)
  /// Refuse (SceneError, before a scene allocates) when its estimated memory exceeds this many bytes;
  /// 0: no limit. The CLI's default is default_memory_limit() (programs/limits.h).
  uint64_t max_memory = 0;
  /// Test hooks: called once a method's error figures are done (its scene, its index in the
  /// method list), and at the end of each timing round (0, 1, …). A hook may call
  /// profile_interrupt(), which makes interruption at a given point reproducible.
  std::function<void(const std::string& scene, size_t method)> after_method_errors;
  std::function<void(int round)> after_round;
};

/// Run a profile and write DIR/profile.json, DIR/profile.csv and DIR/index.html.
/// Returns the number of (scene, method) rows written: every method whose error figures are done,
/// timed or not ("timed" in the JSON; the timed ones' number in *timed_rows). Stops early, keeping
/// what is done, when interrupted via profile_interrupt().
int run_profile(const ProfileOptions& options, int* timed_rows = nullptr);
/// Ask a running profile to stop after the current measurement (async-signal-safe).
void profile_interrupt();
/// Whether a profile was interrupted, and clearing that (for the next run in the same process).
bool profile_interrupted();
void profile_clear_interrupt();
/// How many frames one timing sample takes, given one frame's time: enough for about 10 ms,
/// 1 … 50 (50 for a time at or below 1 ns, or NaN).
int frames_per_sample(double frame_ms);
/// One all-threads timing sample from its frames' times: their median (the midpoint of the two
/// middle ones for an even count; 0 for none), so that the frames in which another process held
/// one of the pool's CPUs do not move it.
double all_threads_sample(std::vector<double> frames);
/// The names of the varyings a scene's fragment program normalizes through texCUBE.
std::vector<std::string> profile_sites(const Scene& scene);

/// `cgpipe profile [SCENE…] [--size N] [--methods LIST] [--repeats K] [--threads N] -o DIR`.
void add_profile_command(CLI::App& app);

}  // namespace cgprog
