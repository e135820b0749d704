// Normal maps from height fields (spec §4) and the procedural brick height field.
#pragma once

#include <array>
#include <vector>

#include "texture.h"

namespace tex {

/// Heights in texel-width units (times the bump scale); row 0 is t = 0.
struct HeightField {
  int width = 0, height = 0;
  std::vector<float> h;  ///< width * height
  float at(int x, int y) const { return h[static_cast<size_t>(y) * width + x]; }
};

enum class Kernel : uint8_t { Forward, Central, Sobel, Scharr };
enum class Border : uint8_t { Wrap, Clamp };
/// Green channel convention: Up = OpenGL (+Y is increasing t, "above"), Down = DirectX.
enum class Green : uint8_t { Up, Down };
std::string_view to_string(Kernel);
std::string_view to_string(Border);
std::string_view to_string(Green);
bool parse(std::string_view, Kernel&);
bool parse(std::string_view, Border&);
bool parse(std::string_view, Green&);

struct NormalMapOptions {
  Kernel kernel = Kernel::Forward;  ///< the book's: n = normalize(Hg − Hr, Hg − Ha, 1)
  float scale = 1.0f;               ///< bump scale multiplying height differences
  Border border = Border::Wrap;
  Green green = Green::Up;
};

/// Unit normals, one per texel, row 0 = t = 0. Kernels are scaled so that a ramp of slope k gives
/// normalize(−k, 0, 1) with each of them.
std::vector<std::array<float, 3>> normals_from_height(const HeightField&, const NormalMapOptions&);

/// A range-compressed normal map texture (RGB8, RGB16 or RGB32F) with an optional mip chain made by
/// MipFilter::NormalAverage.
Texture2D make_normal_map(const HeightField&, const NormalMapOptions&, Format format = Format::RGB8,
                          bool mipmaps = true);

/// The procedural brick wall with the Toolkit's layout at size x size (default 128: 8 courses of
/// 16 texels, bricks about 48 texels long, alternate courses offset by half a brick, mortar grooves
/// about 3 texels wide, bevelled edges). Heights in texel units: brick face 0, mortar about −2.5.
HeightField brick_height_field(int size = 128);

}  // namespace tex
