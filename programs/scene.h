// Scenes: everything a render needs, as plain data. The built-in scenes (the Toolkit's 21–24 and
// the §8.4–8.5 extras) are Scene values; JSON scene files (scene_json.h) map onto the same struct,
// so `cgpipe run torus --print-scene` prints exactly what `cgpipe run FILE.json` reads.
//
// CONTRACT between programs/ parts (renderer, CLI, scene files): extend, do not break.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler.h"
#include "textures/texture.h"

namespace cgprog {

/// Every error in a scene (built-in or file): one line, naming the input (file, key, line).
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using vec3 = std::array<float, 3>;
using vec4 = std::array<float, 4>;

struct Camera {
  vec3 eye{0, 0, 20}, center{0, 0, 0}, up{0, 1, 0};  ///< gluLookAt
  float fovy_degrees = 75.0f;                         ///< gluPerspective
  float aspect = 0.0f;                                ///< 0: width / height of the framebuffer
  float z_near = 0.1f, z_far = 100.0f;
};

/// Where the geometry comes from.
struct Geometry {
  std::string shape = "wall";  ///< built-in: "wall", "room", "torus", "sphere" (mesh scene), or "obj"
  std::string obj_path;        ///< when shape == "obj"
  int rings = 40, sides = 20;  ///< torus patch columns x rows; sphere slices x stacks
  float ring_radius = 6.0f, tube_radius = 2.0f;  ///< torusInfo = (M, N)
  float sphere_radius = 6.0f;  ///< shape "sphere"
  float obj_fit_radius = 6.0f; ///< shape "obj": > 0 centres the mesh and scales it to this bounding radius; 0 keeps it as is
};

/// A 2D texture: procedural brick normal map, or an image file (a normal map, or a height field
/// converted with the normal-map options).
struct Texture2DSpec {
  std::string source = "brick";   ///< "brick", "normal-image" (file holds normals), "height-image" (file holds heights), "decal-checker" (procedural decal+gloss)
  std::string path;               ///< for the image sources
  int size = 128;                 ///< procedural size
  tex::NormalMapOptions normal_map{.kernel = tex::Kernel::Forward, .scale = 1.0f};
  int channel = 0;                ///< height-image: channel holding heights
  tex::Format format = tex::Format::RGB8;
  bool mipmaps = true;
  tex::SamplerState sampler{.min_filter = tex::Filter::LinearMipmapLinear, .mag_filter = tex::Filter::Linear};
};

/// The normalization cube map, or the method standing in for it (--normalize).
struct CubeSpec {
  int size = 32;
  tex::Format format = tex::Format::RGB8;
  tex::CubeEncoding encoding = tex::CubeEncoding::Toolkit;
  bool mipmaps = false;
  tex::NormalizeMethod method = tex::NormalizeMethod::CubeMap;
  uint8_t math = 0;          ///< with method == Math: a tex::MathNormalize (textures/normalizers.h), 0 = float
  bool renormalize = false;  ///< normalize again after the cube lookup
  tex::SamplerState sampler{.min_filter = tex::Filter::Linear, .mag_filter = tex::Filter::Linear,
                            .wrap_s = tex::Wrap::ClampToEdge, .wrap_t = tex::Wrap::ClampToEdge};
};

/// The Toolkit's animation: frame N of its light or eye motion (programs/README.md has the formulas).
/// When kind != "none", render() replaces the animated values (light_position, or camera.eye and
/// eye_position) by those of frame `frame`, starting from light_angle / the Toolkit's start values.
struct Animation {
  std::string kind = "none";  ///< "none", "light-orbit" (21/22), "light-orbit-sweep" (23), "eye-orbit" (24)
  int frame = 0;              ///< 0 … 10 000 000
};

struct Scene {
  std::string name;         ///< "wall", "specular-wall", "floor", "torus", "mesh", "decal-gloss", …
  std::string description;
  std::string vertex_program = "C8E1v_bumpWall";
  std::string fragment_program = "C8E2f_bumpSurf";
  int width = 400, height = 400;
  vec4 clear_color{0.1f, 0.3f, 0.6f, 0.0f};
  bool depth_test = true;
  cgp::CullFace cull = cgp::CullFace::None;
  Camera camera;
  Geometry geometry;
  vec3 light_position{-9.4600f, -8.1705f, 4.0f};  ///< object space
  float light_angle = 4.0f;                        ///< the Toolkit's animated angle (radians) at frame 0
  vec3 eye_position{0, 0, 20};                     ///< object-space eye uniform (usually camera.eye)
  // Fragment uniforms (C8E4f and the §8.5 programs)
  float ambient = 0.2f;
  vec4 LMd{0.8f, 0.7f, 0.2f, 0.0f};
  vec4 LMs{0.5f, 0.5f, 0.8f, 0.0f};
  Texture2DSpec normal_map;
  std::optional<Texture2DSpec> decal;  ///< decal-gloss only
  CubeSpec normalize_cube;
  Animation animation;
  bool draw_light_marker = true;       ///< the yellow sphere (fixed-function) of 21–23
};

/// Names of the built-in scenes, in `cgpipe scenes` order.
std::vector<std::string> builtin_scene_names();
/// A built-in scene by name; throws SceneError listing the valid names when unknown.
Scene builtin_scene(const std::string& name);
/// Check every value (sizes 1..16384, fov in (0, 180), finite numbers, known program pair …);
/// throws SceneError naming the field.
void validate(const Scene&);

struct RenderOptions {
  int threads = -1;                       ///< -1: all cores; 0: inline
  cgp::LaneMode lanes = cgp::LaneMode::Simd;
  bool float_color = false;               ///< keep an RGBA32F buffer (for -o x.exr)
  std::vector<std::string> dumps;         ///< --dump names
  bool stats = false;
  bool pixel_lanes = true;  ///< cgp::DrawOptions::pixel_lanes (off only to compare)
};

struct RenderResult {
  cgp::Framebuffer framebuffer{1, 1};
  cgp::FrameStats stats;
  cgp::DumpBuffers dumps;
  cgp::Explanation explanation;
  /// Every name `--dump` accepts for this scene: "depth", the fragment Input binding names and the
  /// names the fragment program records. Filled by render() (may be empty: the CLI then lists
  /// "depth", "color" and the explanation's varyings). Added for the CLI (programs/main.cpp).
  std::vector<std::string> dump_names;
};

/// The scene with its animation applied for animation.frame (a copy; kind "none": unchanged).
Scene apply_animation(const Scene&);

/// Render a scene (validated first). Throws SceneError / tex::Error / cgp::Error on bad input.
RenderResult render(const Scene&, const RenderOptions& = {});
/// What the instantiated pipeline for this scene does, without rendering.
cgp::Explanation explain(const Scene&, const RenderOptions& = {});

/// The program pairs compiled in (vertex, fragment), for validation and error messages.
struct ProgramPair {
  std::string vertex, fragment;
};
std::vector<ProgramPair> program_pairs();

/// A scene prepared once (validated, animation applied, textures, geometry, thread pool) and
/// rendered any number of times: what render() does per call, for benchmarks and frame sequences.
class Renderer {
 public:
  explicit Renderer(const Scene&, const RenderOptions& = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  RenderResult render();
  /// The same frame drawn on `pool` instead of the renderer's own threads (null: inline on the
  /// calling thread); the image does not depend on it. For callers that keep many renderers and
  /// one pool (`cgpipe profile`).
  RenderResult render(cgp::ThreadPool* pool);
  cgp::Explanation explain() const;
  const Scene& scene() const;  ///< with the animation applied

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cgprog
