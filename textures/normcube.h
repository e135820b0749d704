// Normalization cube maps: texel (x, y) of face f holds the range-compressed unit vector pointing
// through that texel's centre (spec §3), so texCUBE(cube, v) ≈ 0.5 * normalize(v) + 0.5.
#pragma once

#include "texture.h"

namespace tex {

enum class CubeEncoding : uint8_t {
  Toolkit,  ///< byte = floor(128 + 127 * n), the Cg Toolkit's normcm_image.h (RGB8 only; bytes 1…254)
  Nearest,  ///< round-to-nearest of 0.5 * n + 0.5 in the format's range (UNORM8/16), or float
};
std::string_view to_string(CubeEncoding);
bool parse(std::string_view, CubeEncoding&);

/// The unnormalized direction through texel centre (x, y) of face f of a size x size face (spec §3 table).
std::array<double, 3> cube_texel_direction(CubeFace f, int x, int y, int size);

/// A normalization cube map, faces size x size (1 … 4096), in RGB8, RGB16 or RGB32F.
/// Throws tex::Error for other sizes/formats or Toolkit encoding with a non-RGB8 format.
TextureCube make_normalization_cube(int size, Format format = Format::RGB8,
                                    CubeEncoding encoding = CubeEncoding::Toolkit, bool mipmaps = false);

}  // namespace tex
