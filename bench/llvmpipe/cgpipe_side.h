// The cgpipe side of the comparison: one Chapter 8 scene prepared once (mesh, uniforms, textures,
// framebuffer, thread pool) and drawn per frame straight through cgp::Pipeline<VP, FP>::draw, so a
// timed frame is clear + draw, like the GL frame. The same scene is also exported as a RefScene
// (ref_scene.h) with the very same vertices, matrix, uniforms and texture bytes for OpenGL.
#pragma once

#include <memory>
#include <string>

#include "pipeline/pipeline.h"
#include "programs/scene.h"
#include "ref_scene.h"

namespace lpbench {

/// A built-in scene ("wall", "specular-wall", "torus") at size x size, frame 0, without the light
/// marker, with the cube map or math normalize; its textures built once by textures/.
struct BenchScene {
  cgprog::Scene scene;
  std::shared_ptr<const tex::Texture2D> normal_map;
  std::shared_ptr<const tex::TextureCube> cube;
  RefScene ref;  ///< the same scene for the GL reference
};
BenchScene make_bench_scene(const std::string& name, int size, bool math_normalize);

class CgpipeRenderer {
 public:
  /// threads: cgp::ThreadPool(threads) (0 and 1: inline on the caller).
  CgpipeRenderer(const BenchScene&, int threads);
  ~CgpipeRenderer();
  CgpipeRenderer(const CgpipeRenderer&) = delete;
  CgpipeRenderer& operator=(const CgpipeRenderer&) = delete;

  /// One frame: clear colour and depth, draw. Adds counters to `stats` when given.
  void draw_frame(cgp::FrameStats* stats = nullptr);
  /// Coverage only: clear to black, draw the same vertex program with a flat white fragment program.
  void draw_coverage();
  /// The colour buffer, packed (width * height * 4 bytes, rows bottom-up).
  std::vector<uint8_t> rgba8() const;
  /// The clear colour as this framebuffer stores it (RGBA8).
  std::array<uint8_t, 4> clear_rgba8() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lpbench
