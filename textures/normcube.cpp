// Normalization cube maps (spec §3): each texel holds the range-compressed unit vector through its centre.
#include "textures/normcube.h"

#include <cmath>
#include <string>

#include "textures/texel_codec.h"

namespace tex {

std::string_view to_string(CubeEncoding e) { return e == CubeEncoding::Toolkit ? "toolkit" : "nearest"; }
bool parse(std::string_view s, CubeEncoding& e) {
  if (s == "toolkit") e = CubeEncoding::Toolkit;
  else if (s == "nearest") e = CubeEncoding::Nearest;
  else return false;
  return true;
}

std::array<double, 3> cube_texel_direction(CubeFace f, int x, int y, int size) {
  const double sc = 2.0 * (x + 0.5) / size - 1.0;
  const double tc = 2.0 * (y + 0.5) / size - 1.0;
  switch (f) {
    case CubeFace::PosX: return {1.0, -tc, -sc};
    case CubeFace::NegX: return {-1.0, -tc, sc};
    case CubeFace::PosY: return {sc, 1.0, tc};
    case CubeFace::NegY: return {sc, -1.0, -tc};
    case CubeFace::PosZ: return {sc, -tc, 1.0};
    case CubeFace::NegZ: return {-sc, -tc, -1.0};
  }
  return {0.0, 0.0, 1.0};
}

TextureCube make_normalization_cube(int size, Format format, CubeEncoding encoding, bool mipmaps) {
  if (size < 1 || size > 4096)
    throw Error("normalization cube map: face size " + std::to_string(size) + " out of range (1 to 4096)");
  if (format != Format::RGB8 && format != Format::RGB16 && format != Format::RGB32F)
    throw Error("normalization cube map: format " + std::string(to_string(format)) +
                " not supported (rgb8, rgb16 or rgb32f)");
  if (encoding == CubeEncoding::Toolkit && format != Format::RGB8)
    throw Error("normalization cube map: the toolkit encoding is defined for rgb8 only, not " +
                std::string(to_string(format)));
  std::array<Texture2D, 6> faces;
  const int bpt = bytes_per_texel(format);
  for (int f = 0; f < 6; ++f) {
    std::vector<uint8_t> data(static_cast<size_t>(size) * size * bpt);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const auto v = cube_texel_direction(static_cast<CubeFace>(f), x, y, size);
        const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        uint8_t* p = data.data() + (static_cast<size_t>(y) * size + x) * bpt;
        for (int c = 0; c < 3; ++c) {
          const double n = v[c] / len;
          if (encoding == CubeEncoding::Toolkit) {
            // floor(128 + 127 n): the argument is in [1, 255), so the byte is 1 … 254.
            p[c] = static_cast<uint8_t>(std::floor(128.0 + 127.0 * n));
          } else {
            detail::store_channel(format, p, c, 0.5 * n + 0.5);
          }
        }
      }
    faces[f] = Texture2D(format, size, size, std::move(data));
    if (mipmaps) faces[f].generate_mipmaps(MipFilter::Box);
  }
  return TextureCube(std::move(faces));
}

}  // namespace tex
