// A scene as plain data for the reference renderer: vertex arrays, triangle indices, uniforms and
// the texture bytes, with no cgpipe types in it. cgpipe_side.cpp fills it from a cgprog::Scene and
// cgpipe's own textures; gl_reference.cpp draws it through OpenGL (llvmpipe or softpipe via OSMesa).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lpbench {

/// The program pair, as the scene names it.
enum class ProgramPair : uint8_t {
  BumpWall,      ///< C8E1v_bumpWall + C8E2f_bumpSurf (attributes: position float4, texCoord float2)
  SpecularWall,  ///< C8E3v_specWall + C8E4f_specSurf (the same attributes)
  Torus,         ///< C8E6v_torus + C8E4f_specSurf (attribute: parametric float2)
};

struct TextureLevel {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< RGB8, row 0 = t = 0 (as glTexImage2D reads it)
};

struct RefScene {
  std::string name;
  ProgramPair programs = ProgramPair::BumpWall;
  int width = 0, height = 0;
  std::array<float, 4> clear_color{0.1f, 0.3f, 0.6f, 0.0f};
  bool depth_test = true;
  bool math_normalize = false;  ///< texCUBE(normalizeCube, v) replaced by 0.5 * v * (1/sqrt(v.v)) + 0.5

  /// Interleaved attributes: BumpWall/SpecularWall 6 floats (x, y, z, w, s, t), Torus 2 floats (s, t).
  std::vector<float> vertices;
  int floats_per_vertex = 6;
  std::vector<uint32_t> indices;  ///< independent triangles

  std::array<float, 16> model_view_proj{};  ///< column-major (GL storage)
  std::array<float, 3> light_position{}, eye_position{};
  std::array<float, 2> torus_info{6.0f, 2.0f};
  float ambient = 0.2f;
  std::array<float, 4> LMd{}, LMs{};

  std::vector<TextureLevel> normal_map;  ///< mip levels 0…
  int cube_size = 32;
  std::array<std::vector<uint8_t>, 6> cube_faces;  ///< RGB8, GL order +X, −X, +Y, −Y, +Z, −Z
};

}  // namespace lpbench
