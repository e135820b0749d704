// cgpipe: the command line. Subcommands `run`, `render-all`, `scenes`, and the texture commands of
// programs/cmd_textures.h. Every command, flag and exit code is documented in programs/CLI.md.
//
// Errors: one line on stderr, "cgpipe: error: …", naming the input; exit codes
//   0 ok · 1 internal error · 2 usage (unknown flag, scene, value or name) · 3 input (scene file,
//   texture, OBJ, values) · 4 output (cannot write) · 130 interrupted (SIGINT between frames).
// GCC 12 reports a false -Wrestrict inside CLI11's Formatter (std::operator+(const char*, string&&),
// GCC bug 105329); it is not in our code, and -Werror would stop the build.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "programs/limits.h"
#include "programs/output.h"
#include "programs/scene.h"
#include "programs/scene_json.h"
#include "textures/image_io.h"
#include "textures/texture.h"

#include "programs/cmd_textures.h"
#include "programs/profile.h"
#include "programs/stability.h"

namespace fs = std::filesystem;
using cgprog::Scene;

namespace {

enum Exit : int { kOk = 0, kInternal = 1, kUsage = 2, kInput = 3, kIo = 4, kInterrupted = 130 };

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

volatile std::sig_atomic_t g_interrupted = 0;
/// The first Ctrl-C stops after the current frame; a second one ends the program at once, first
/// removing the temporary files being written (so even then nothing is left behind).
extern "C" void on_sigint(int) {
  if (g_interrupted) {
    tex::remove_registered_temporaries();
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
  }
  g_interrupted = 1;
}

/// What is being done, for "out of memory rendering …".
std::string g_activity = "starting";

void install_sigint_handler() {
  struct sigaction old {};
  if (sigaction(SIGINT, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) return;  // a background job: stay deaf
  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
}

/// The message on one line, with no control characters a terminal would act on.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  std::replace_if(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }, '?');
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}
int report(int code, const std::string& message) {
  std::fflush(stdout);
  std::cerr << "cgpipe: error: " << one_line(message) << std::endl;
  return code;
}
/// "label: message" unless the message already names the label.
std::string labelled(const std::string& label, const std::string& message) {
  if (label.empty() || message.rfind(label, 0) == 0 || message.rfind("scene '" + label + "'", 0) == 0) return message;
  return label + ": " + message;
}
std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

template <class E>
E parse_flag(const std::string& flag, const std::string& value, const std::vector<E>& all) {
  for (E e : all) {
    std::string name;
    if constexpr (std::is_same_v<E, cgp::CullFace> || std::is_same_v<E, cgp::LaneMode>) {
      name = cgprog::names::to_string(e);
    } else {
      name = to_string(e);
    }
    std::string a = name, b = value;
    for (auto* s : {&a, &b})
      for (char& c : *s) c = c == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (a == b) return e;
  }
  throw UsageError(flag + ": unknown value '" + value + "'; valid values: " + cgprog::names::list(all));
}

// ---- run ---------------------------------------------------------------------------------------

struct RunArgs {
  std::string scene, output, size, lanes, normalize, math, cube_format, cube_encoding, filter, precision;
  std::string frames, dump, dump_file, mesh, max_memory;
  int threads = -1, cube_size = 0, frame = 0;
  bool explain = false, stats = false, print_scene = false, alpha = false, renormalize = false, quiet = false;
  CLI::Option *o_frame = nullptr, *o_cube_size = nullptr, *o_renormalize = nullptr;
};

bool is_builtin(const std::string& name) {
  auto names = cgprog::builtin_scene_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// A built-in scene name or a scene file; `label` names it in messages.
Scene load_source(const std::string& arg, std::string& label) {
  label = arg;
  std::error_code ec;
  const bool looks_like_file = arg.find('/') != std::string::npos || fs::path(arg).extension() == ".json";
  if (!looks_like_file && is_builtin(arg)) return cgprog::builtin_scene(arg);
  if (looks_like_file || fs::is_regular_file(arg, ec)) {
    try {
      return cgprog::load_scene_file(arg);
    } catch (const cgprog::SceneError& e) {
      throw InputError(e.what());
    }
  }
  throw UsageError("unknown scene '" + arg + "'; built-in scenes: " + join(cgprog::builtin_scene_names()) +
                   " (or give a FILE.json, or 'all')");
}

void parse_size(const std::string& text, int& w, int& h) {
  auto number = [&](const std::string& s, int& out) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw UsageError("--size: expected N or WxH (e.g. 400 or 640x480), got '" + text + "'");
    out = std::stoi(s);
  };
  auto x = text.find_first_of("xX");
  if (x == std::string::npos) {
    number(text, w);
    h = w;
  } else {
    number(text.substr(0, x), w);
    number(text.substr(x + 1), h);
  }
}

/// Filter flags set the normal map's (and decal's) minification filter; magnification takes the
/// filter's base (nearest or linear), as magnification has no mipmaps.
void apply_filter(tex::SamplerState& s, tex::Filter f) {
  s.min_filter = f;
  switch (f) {
    case tex::Filter::Nearest:
    case tex::Filter::NearestMipmapNearest:
    case tex::Filter::NearestMipmapLinear: s.mag_filter = tex::Filter::Nearest; break;
    default: s.mag_filter = tex::Filter::Linear; break;
  }
}

void apply_run_flags(const RunArgs& a, Scene& s, cgprog::RenderOptions& opts) {
  namespace n = cgprog::names;
  if (!a.size.empty()) parse_size(a.size, s.width, s.height);
  if (a.threads < -1) throw UsageError("--threads: expected -1 (all cores), 0 (inline) or a count, got " + std::to_string(a.threads));
  opts.threads = a.threads;
  if (!a.lanes.empty()) opts.lanes = parse_flag("--lanes", a.lanes, n::all_lane_modes());
  if (!a.normalize.empty()) s.normalize_cube.method = parse_flag("--normalize", a.normalize, n::all_normalize_methods());
  if (!a.math.empty()) {
    s.normalize_cube.method = tex::NormalizeMethod::Math;
    s.normalize_cube.math = static_cast<uint8_t>(parse_flag("--math", a.math, n::all_math_normalizers()));
  }
  if (a.o_renormalize && *a.o_renormalize) s.normalize_cube.renormalize = a.renormalize;
  if (a.o_cube_size && *a.o_cube_size) s.normalize_cube.size = a.cube_size;
  if (!a.cube_format.empty()) s.normalize_cube.format = parse_flag("--cube-format", a.cube_format, n::all_formats());
  if (!a.cube_encoding.empty())
    s.normalize_cube.encoding = parse_flag("--cube-encoding", a.cube_encoding, n::all_cube_encodings());
  if (!a.filter.empty()) {
    tex::Filter f = parse_flag("--filter", a.filter, n::all_filters());
    apply_filter(s.normal_map.sampler, f);
    if (s.decal) apply_filter(s.decal->sampler, f);
  }
  if (!a.precision.empty()) {
    tex::Precision p = parse_flag("--precision", a.precision, n::all_precisions());
    s.normal_map.sampler.precision = p;
    if (s.decal) s.decal->sampler.precision = p;
    s.normalize_cube.sampler.precision = p;
  }
  if (!a.mesh.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(a.mesh, ec)) throw InputError("cannot read mesh '" + a.mesh + "': no such file");
    s.geometry.shape = "obj";
    s.geometry.obj_path = fs::absolute(a.mesh, ec).lexically_normal().string();
  }
  if (a.o_frame && *a.o_frame) s.animation.frame = a.frame;
}

/// Files a scene reads must exist: say which, before the renderer gets to them.
void check_input_files(const Scene& s, const std::string& label) {
  std::error_code ec;
  auto need = [&](const std::string& path, const char* key, const char* what) {
    if (path.empty()) throw InputError(labelled(label, std::string(key) + ": no " + what + " file given"));
    if (!fs::is_regular_file(path, ec))
      throw InputError(labelled(label, std::string(key) + ": cannot read " + what + " '" + path + "': no such file"));
  };
  if (s.geometry.shape == "obj") need(s.geometry.obj_path, "geometry.obj", "mesh");
  auto texture = [&](const cgprog::Texture2DSpec& t, const char* key) {
    if (t.source == "normal-image" || t.source == "height-image" || !t.path.empty()) need(t.path, key, "texture");
  };
  texture(s.normal_map, "normalMap.path");
  if (s.decal) texture(*s.decal, "decal.path");
}

/// The memory a render needs must fit `limit` (0: no limit), before anything is allocated.
void check_scene_memory(const Scene& s, const cgprog::RenderOptions& opts, bool writes_image, bool dump_file,
                        uint64_t limit, const std::string& label) {
  try {
    cgprog::check_memory(cgprog::estimate_memory(s, opts, writes_image, dump_file), limit);
  } catch (const cgprog::SceneError& e) {
    throw InputError(labelled(label, e.what()));
  } catch (const tex::Error& e) {
    throw InputError(labelled(label, e.what()));
  }
}

void validate_scene(const Scene& s, const std::string& label) {
  try {
    cgprog::validate(s);
  } catch (const cgprog::SceneError& e) {
    throw InputError(labelled(label, e.what()));
  }
  check_input_files(s, label);
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b == std::string::npos) continue;
    item = item.substr(b, e - b + 1);
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  return out;
}

/// Names --dump accepts, for the error message.
std::vector<std::string> valid_dump_names(const cgprog::RenderResult& r) {
  std::vector<std::string> names = r.dump_names;
  auto add = [&](const std::string& n) {
    if (!n.empty() && std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  if (names.empty()) {
    add("depth");
    for (const auto& v : r.explanation.varyings) add(v.substr(0, v.find(" (")));  // "name (TEXCOORD1, 3 floats)"
  }
  add("color");
  for (const auto& b : r.dumps.buffers) add(b.name);
  return names;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Rendered {
  cgprog::RenderResult result;
  double ms = 0;
};
Rendered render_scene(const Scene& s, const cgprog::RenderOptions& opts, const std::string& label) {
  g_activity = "rendering " + label + " (" + std::to_string(s.width) + "x" + std::to_string(s.height) + ")";
  auto t0 = std::chrono::steady_clock::now();
  try {
    Rendered r{cgprog::render(s, opts), 0};
    r.ms = ms_since(t0);
    return r;
  } catch (const cgprog::SceneError& e) {
    // render() checks --dump names before any work and names the flag: an unknown name is a usage
    // error (its message lists the valid names).
    if (!opts.dumps.empty() && std::string_view(e.what()).find("--dump '") != std::string_view::npos)
      throw UsageError(labelled(label, e.what()));
    throw InputError(labelled(label, e.what()));
  } catch (const tex::Error& e) {
    throw InputError(labelled(label, e.what()));
  } catch (const cgp::Error& e) {
    throw InputError(labelled(label, e.what()));
  }
}

int render_all(const std::string& dir_arg, const std::string& size, int threads, const std::string& lanes, bool quiet) {
  const std::string dir = dir_arg.empty() ? "cgpipe-out" : dir_arg;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec && !fs::is_directory(dir)) throw cgprog::IoError("cannot create folder '" + dir + "': " + ec.message());
  cgprog::check_writable_folder_of((fs::path(dir) / "index.html").string());

  cgprog::RenderOptions opts;
  if (threads < -1) throw UsageError("--threads: expected -1 (all cores), 0 (inline) or a count");
  opts.threads = threads;
  if (!lanes.empty()) opts.lanes = parse_flag("--lanes", lanes, cgprog::names::all_lane_modes());
  int w = 0, h = 0;
  if (!size.empty()) parse_size(size, w, h);

  std::vector<cgprog::IndexEntry> entries;
  int first_failure = kOk;
  for (const auto& name : cgprog::builtin_scene_names()) {
    cgprog::IndexEntry e;
    e.name = name;
    try {
      Scene s = cgprog::builtin_scene(name);
      if (!size.empty()) {
        s.width = w;
        s.height = h;
      }
      e.description = s.description;
      e.vertex_program = s.vertex_program;
      e.fragment_program = s.fragment_program;
      e.width = s.width;
      e.height = s.height;
      validate_scene(s, name);
      check_scene_memory(s, opts, true, false, cgprog::default_memory_limit(), name);
      Rendered r = render_scene(s, opts, name);
      const std::string file = name + ".png";
      cgprog::OutputSet out;
      cgprog::write_framebuffer(out.stage((fs::path(dir) / file).string()), r.result.framebuffer, false);
      out.commit();
      e.image = file;
      e.milliseconds = r.ms;
      if (!quiet) std::fprintf(stderr, "cgpipe: wrote %s (%dx%d, %.1f ms)\n", (fs::path(dir) / file).c_str(), s.width, s.height, r.ms);
    } catch (const InputError& x) {
      e.error = one_line(x.what());
      report(kInput, x.what());
      if (first_failure == kOk) first_failure = kInput;
    }
    entries.push_back(e);
    if (g_interrupted) {
      cgprog::write_index_html(dir, entries);
      std::fprintf(stderr, "cgpipe: interrupted after %s; %zu scenes in %s/index.html\n", name.c_str(), entries.size(), dir.c_str());
      return kInterrupted;
    }
  }
  cgprog::write_index_html(dir, entries);
  std::printf("%s\n", (fs::path(dir) / "index.html").c_str());
  if (!quiet) std::fprintf(stderr, "cgpipe: rendered %zu scenes into %s/; open %s/index.html\n", entries.size(), dir.c_str(), dir.c_str());
  return first_failure;
}

int run_command(RunArgs& a) {
  if (a.scene == "all") {
    if (!a.dump.empty() || !a.frames.empty() || a.explain || a.print_scene || a.stats)
      throw UsageError("'run all' takes only -o DIR, --size, --threads, --lanes, -q");
    return render_all(a.output, a.size, a.threads, a.lanes, a.quiet);
  }
  // Flags are checked before anything is read or rendered.
  cgprog::ImageKind kind{};
  if (!a.output.empty() && !cgprog::image_kind(a.output, kind))
    throw UsageError("-o: unsupported output '" + a.output + "'; the name must end in .png or .exr");
  const std::vector<std::string> dumps = split_list(a.dump);
  std::string dump_file = a.dump_file;
  if (!dump_file.empty() && fs::path(dump_file).extension() != ".exr")
    throw UsageError("--dump-file: '" + dump_file + "' must end in .exr");
  if (!dumps.empty() && dump_file.empty()) {
    if (a.output.empty()) throw UsageError("--dump needs -o FILE or --dump-file FILE.exr to name the dump file");
    dump_file = cgprog::dump_path_for(a.output);
  }
  if (dumps.empty() && !dump_file.empty()) throw UsageError("--dump-file needs --dump LIST");
  int first = 0, last = 0;
  bool sequence = false;
  if (!a.frames.empty()) {
    auto colon = a.frames.find(':');
    auto digits = [](const std::string& s) {
      return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
    };
    std::string sa = a.frames.substr(0, colon), sb = colon == std::string::npos ? "" : a.frames.substr(colon + 1);
    if (colon == std::string::npos || !digits(sa) || !digits(sb))
      throw UsageError("--frames: expected A:B (e.g. 0:99), got '" + a.frames + "'");
    first = std::stoi(sa);
    last = std::stoi(sb);
    if (last < first) throw UsageError("--frames: the last frame " + sb + " is before the first " + sa);
    if (last > 10'000'000) throw InputError("--frames: the last frame " + sb + " is past frame 10000000 (animation.frame's range)");
    sequence = true;
  }
  if (a.o_frame && *a.o_frame && a.frame < 0) throw UsageError("--frame: expected a frame number >= 0");
  uint64_t memory_limit = cgprog::default_memory_limit();
  if (!a.max_memory.empty() && !cgprog::parse_byte_size(a.max_memory, memory_limit))
    throw UsageError("--max-memory: expected a size such as 8G, 512M or 0 (no limit), got '" + a.max_memory + "'");

  std::string label;
  Scene scene = load_source(a.scene, label);
  cgprog::RenderOptions opts;
  apply_run_flags(a, scene, opts);
  validate_scene(scene, label);

  if (a.print_scene) {
    std::cout << cgprog::to_json(scene).dump(2) << std::endl;
    return kOk;
  }
  opts.float_color = !a.output.empty() && kind == cgprog::ImageKind::Exr;
  opts.stats = a.stats;
  for (const auto& d : dumps)
    if (d != "color") opts.dumps.push_back(d);
  if (opts.dumps.empty() && !dumps.empty()) opts.dumps.push_back("depth");  // "color" only: still a dump render
  check_scene_memory(scene, opts, !a.output.empty(), !dumps.empty(), memory_limit, label);

  if (a.explain) {
    g_activity = "explaining " + label;
    try {
      std::cout << cgprog::explain(scene, opts).to_text();
    } catch (const cgprog::SceneError& e) {
      throw InputError(labelled(label, e.what()));
    } catch (const tex::Error& e) {
      throw InputError(labelled(label, e.what()));
    } catch (const cgp::Error& e) {
      throw InputError(labelled(label, e.what()));
    }
    std::cout.flush();
    if (a.output.empty() && dumps.empty() && !a.stats) return kOk;
  }

  // Outputs: the folders must be writable before anything long starts.
  if (!a.output.empty()) cgprog::check_writable_folder_of(a.output);
  if (!dump_file.empty()) cgprog::check_writable_folder_of(dump_file);

  if (!sequence) {
    first = last = scene.animation.frame;
  }
  nlohmann::json all_stats = nlohmann::json::array();
  int written = 0;
  for (int f = first; f <= last; ++f) {
    scene.animation.frame = f;
    const std::string frame_label = sequence ? label + " frame " + std::to_string(f) : label;
    Rendered r = render_scene(scene, opts, frame_label);
    if (!dumps.empty()) {
      auto missing = cgprog::missing_dumps(r.result.framebuffer, r.result.dumps, dumps);
      if (!missing.empty())
        throw UsageError("--dump: unknown name" + std::string(missing.size() > 1 ? "s " : " ") + "'" +
                         join(missing, "', '") + "' for " + label + "; valid names: " + join(valid_dump_names(r.result)));
    }
    cgprog::OutputSet out;
    std::vector<std::string> files;
    if (!a.output.empty()) {
      files.push_back(sequence ? cgprog::frame_path(a.output, f) : a.output);
      cgprog::write_framebuffer(out.stage(files.back()), r.result.framebuffer, a.alpha);
    }
    if (!dumps.empty()) {
      files.push_back(sequence ? cgprog::frame_path(dump_file, f) : dump_file);
      try {
        cgprog::write_dumps(out.stage(files.back()), r.result.framebuffer, r.result.dumps, dumps);
      } catch (const std::invalid_argument& e) {
        throw InputError(labelled(label, std::string("--dump: ") + e.what()));
      }
    }
    out.commit();
    ++written;
    if (a.stats) {
      std::string text = r.result.stats.to_json();
      if (!sequence) {
        std::cout << text << (text.empty() || text.back() != '\n' ? "\n" : "");
      } else {
        nlohmann::json entry{{"frame", f}};
        try {
          entry["stats"] = nlohmann::json::parse(text);
        } catch (const nlohmann::json::exception&) {
          entry["stats"] = text;
        }
        all_stats.push_back(entry);
      }
    }
    if (!a.quiet) {
      if (files.empty()) {
        std::fprintf(stderr, "cgpipe: rendered %s (%dx%d) in %.1f ms; nothing written (use -o FILE.png or FILE.exr)\n",
                     frame_label.c_str(), scene.width, scene.height, r.ms);
      } else {
        std::fprintf(stderr, "cgpipe: wrote %s (%dx%d, %.1f ms)\n", join(files).c_str(), scene.width, scene.height, r.ms);
      }
    }
    if (g_interrupted) {
      if (a.stats && sequence) std::cout << all_stats.dump(2) << std::endl;
      std::fprintf(stderr, "cgpipe: interrupted after frame %d; %d frame%s written\n", f, written, written == 1 ? "" : "s");
      return kInterrupted;
    }
  }
  if (a.stats && sequence) std::cout << all_stats.dump(2) << std::endl;
  return kOk;
}

// ---- scenes ------------------------------------------------------------------------------------

int list_scenes(bool as_json) {
  nlohmann::json list = nlohmann::json::array();
  std::vector<Scene> scenes;
  size_t width = 4;
  for (const auto& name : cgprog::builtin_scene_names()) {
    scenes.push_back(cgprog::builtin_scene(name));
    width = std::max(width, name.size());
  }
  for (const auto& s : scenes) {
    if (as_json) {
      list.push_back({{"name", s.name},
                      {"description", s.description},
                      {"vertexProgram", s.vertex_program},
                      {"fragmentProgram", s.fragment_program},
                      {"width", s.width},
                      {"height", s.height}});
    } else {
      std::string programs = s.vertex_program + " + " + s.fragment_program;
      std::printf("%-*s  %-34s  %s\n", static_cast<int>(width), s.name.c_str(), programs.c_str(), s.description.c_str());
    }
  }
  if (as_json) std::cout << list.dump(2) << std::endl;
  return kOk;
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ok; 1 internal error; 2 usage error (unknown flag, scene, value or dump name: the\n"
    "message lists the valid ones); 3 input error (scene file, texture, OBJ, out-of-range values);\n"
    "4 output error (cannot write a file or folder); 130 interrupted (Ctrl-C stops after the current\n"
    "frame and keeps the finished ones). Errors are one line on stderr: \"cgpipe: error: ...\".\n"
    "Documentation: programs/CLI.md.";

int real_main(int argc, char** argv) {
  CLI::App app{"cgpipe: a CPU re-implementation of the Cg pipeline running the bump-mapping programs of\n"
               "Chapter 8 of The Cg Tutorial and the Cg Toolkit scenes 21-24.",
               "cgpipe"};
  app.require_subcommand(1);
  app.footer(kExitCodes);
  app.set_version_flag("--version", "cgpipe 0.1.0");

  RunArgs a;
  CLI::App* run = app.add_subcommand("run", "Render a built-in scene or a scene file (FILE.json); 'run all' = render-all");
  run->footer(kExitCodes);
  run->add_option("scene", a.scene, "Built-in scene name (see 'cgpipe scenes'), FILE.json, or 'all'")->required();
  run->add_option("-o,--output", a.output, "Write the image: OUT.png (8-bit RGB) or OUT.exr (float R,G,B,A)");
  run->add_option("--size", a.size, "Framebuffer size: N (square) or WxH");
  run->add_option("--threads", a.threads, "Worker threads: -1 all cores (default), 0 inline");
  run->add_option("--lanes", a.lanes, "Fragment lanes: simd (default) or scalar (the reference)");
  run->add_option("--normalize", a.normalize, "Normalization: cubemap (default), math, reference, none");
  run->add_option("--math", a.math, "Math normalization (implies --normalize math): float, reference, rsqrt, rsqrt-newton, bit-trick, half, fixed, none");
  a.o_renormalize = run->add_flag("--renormalize,!--no-renormalize", a.renormalize, "Normalize again after the cube lookup");
  a.o_cube_size = run->add_option("--cube-size", a.cube_size, "Normalization cube face size (default 32)");
  run->add_option("--cube-format", a.cube_format, "Cube texel format: rgb8 (default), rgb16, rgb32f");
  run->add_option("--cube-encoding", a.cube_encoding, "Cube encoding: toolkit (default) or nearest");
  run->add_option("--filter", a.filter, "Normal-map (and decal) minification filter, e.g. linear_mipmap_linear, nearest");
  run->add_option("--precision", a.precision, "Texture filtering precision: exact or hardware");
  a.o_frame = run->add_option("--frame", a.frame, "Animation frame to render (default 0)");
  auto* o_frames = run->add_option("--frames", a.frames, "Render frames A..B (inclusive) as OUT_0001.png ...");
  o_frames->excludes(a.o_frame);
  run->add_option("--dump", a.dump, "Dump buffers, comma-separated (depth, color, varyings, recorded values) as EXR layers");
  run->add_option("--dump-file", a.dump_file, "The dump file (default: OUT.dump.exr beside -o)");
  run->add_flag("--explain", a.explain, "Print what the instantiated pipeline does (renders only with -o/--dump/--stats)");
  run->add_flag("--stats", a.stats, "Print the frame's counters as JSON on stdout");
  run->add_flag("--print-scene", a.print_scene, "Print the scene as JSON (after the flags) and exit");
  run->add_flag("--alpha", a.alpha, "PNG output keeps the alpha channel (RGBA)");
  run->add_option("--mesh", a.mesh, "Render this OBJ mesh (sets geometry.shape = obj)");
  run->add_option("--max-memory", a.max_memory, "Refuse runs estimated to need more: 8G, 512M, 0 = no limit (default min(8G, 3/4 of RAM))");
  run->add_flag("-q,--quiet", a.quiet, "No progress lines on stderr");

  std::string all_dir, all_size, all_lanes;
  int all_threads = -1;
  bool all_quiet = false;
  CLI::App* all = app.add_subcommand("render-all", "Render every built-in scene into DIR with an index.html");
  all->footer(kExitCodes);
  all->add_option("-o,--output", all_dir, "Output folder (default cgpipe-out)");
  all->add_option("--size", all_size, "Framebuffer size for every scene: N or WxH (default: each scene's)");
  all->add_option("--threads", all_threads, "Worker threads: -1 all cores (default), 0 inline");
  all->add_option("--lanes", all_lanes, "Fragment lanes: simd (default) or scalar");
  all->add_flag("-q,--quiet", all_quiet, "No progress lines on stderr");

  bool scenes_json = false;
  CLI::App* scenes = app.add_subcommand("scenes", "List the built-in scenes with their program pairs");
  scenes->add_flag("--json", scenes_json, "As a JSON array");

  cgprog::add_texture_commands(app);
  cgprog::add_profile_command(app);
  cgprog::add_stability_command(app);

  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> commands;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) commands.push_back(sub->get_name());
    if (std::find(commands.begin(), commands.end(), argv[1]) == commands.end())
      throw UsageError(std::string("unknown command '") + argv[1] + "'; commands: " + join(commands) +
                       " (see 'cgpipe --help')");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {  // a texture command's callback asked for an exit code
    std::string what = e.what();
    if (!what.empty() && e.get_exit_code() != 0) return report(e.get_exit_code(), what);
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    return report(kUsage, std::string(e.what()) + " (see 'cgpipe --help')");
  }
  if (*run) return run_command(a);
  if (*all) return render_all(all_dir, all_size, all_threads, all_lanes, all_quiet);
  if (*scenes) return list_scenes(scenes_json);
  return kOk;  // a texture command ran in its callback
}

}  // namespace

int main(int argc, char** argv) {
  install_sigint_handler();
  try {
    return real_main(argc, argv);
  } catch (const UsageError& e) {
    return report(kUsage, e.what());
  } catch (const InputError& e) {
    return report(kInput, e.what());
  } catch (const cgprog::IoError& e) {
    return report(kIo, e.what());
  } catch (const cgprog::SceneError& e) {
    return report(kInput, e.what());
  } catch (const tex::Error& e) {
    return report(kInput, e.what());
  } catch (const cgp::Error& e) {
    return report(kInput, e.what());
  } catch (const nlohmann::json::exception& e) {
    return report(kInput, e.what());
  } catch (const std::bad_alloc&) {
    return report(kInput, "out of memory " + g_activity);
  } catch (const fs::filesystem_error& e) {
    return report(kIo, e.what());
  } catch (const std::exception& e) {
    return report(kInternal, std::string("internal error: ") + e.what());
  } catch (...) {
    return report(kInternal, "internal error: unknown exception");
  }
}
