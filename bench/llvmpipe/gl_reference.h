// The reference: the same scene drawn by Mesa through OSMesa (llvmpipe, or softpipe when the
// process runs with GALLIUM_DRIVER=softpipe), with GLSL ports of the Chapter 8 Cg programs.
//
// Mesa creates its gallium screen once per process and reads LP_NUM_THREADS / GALLIUM_DRIVER then,
// so one process serves one driver and one thread count (the bench starts a child per setting).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ref_scene.h"

namespace lpbench {

/// The GLSL sources for a program pair (vertex, fragment), exactly as compiled; `coverage` gives the
/// flat-white fragment program used for coverage-only renders.
std::string glsl_vertex_source(ProgramPair);
std::string glsl_fragment_source(ProgramPair, bool math_normalize, bool coverage = false);

class GlReference {
 public:
  /// An OSMesa RGBA context, core profile 3.3 (compatibility 3.0 as a fallback), 24-bit depth.
  /// Throws std::runtime_error when no context can be made.
  GlReference();
  ~GlReference();
  GlReference(const GlReference&) = delete;
  GlReference& operator=(const GlReference&) = delete;

  const std::string& renderer() const { return renderer_; }  ///< GL_RENDERER
  const std::string& version() const { return version_; }    ///< GL_VERSION

  /// Size the colour buffer, compile and link the programs, upload buffers and textures.
  /// Throws std::runtime_error with the GL info log on a compile or link error.
  void prepare(const RefScene&);
  double last_compile_ms() const { return compile_ms_; }  ///< glCompileShader … glLinkProgram
  double last_upload_ms() const { return upload_ms_; }    ///< textures and vertex buffers

  /// One frame: glClear, glDrawElements, glFinish (OSMesa copies into the user buffer at glFinish).
  void draw_frame();
  /// Only glClear (colour and depth) and glFinish: shows how this driver stores the clear colour.
  void draw_clear();
  /// Coverage only: clear to black, draw with the flat white fragment program, glFinish.
  void draw_coverage();
  /// The user buffer, width * height * 4 bytes, row 0 = bottom (OSMesa's default Y-up).
  const uint8_t* rgba8() const { return color_.data(); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Gl;  // function pointers from OSMesaGetProcAddress
  void make_current(int width, int height);
  void release_objects();
  unsigned link(const std::string& vs, const std::string& fs);

  void* ctx_ = nullptr;  // OSMesaContext
  std::unique_ptr<Gl> gl_;
  std::string renderer_, version_;
  std::vector<uint8_t> color_;
  int width_ = 0, height_ = 0;
  RefScene scene_;
  unsigned program_ = 0, coverage_program_ = 0, vao_ = 0, vbo_ = 0, ebo_ = 0, normal_map_ = 0, cube_ = 0;
  double compile_ms_ = 0, upload_ms_ = 0;
};

}  // namespace lpbench
