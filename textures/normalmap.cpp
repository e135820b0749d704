// Normal maps from height fields (spec §4) and the procedural brick height field.
#include "textures/normalmap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "textures/texel_codec.h"
#include "textures/enum_names.h"

namespace tex {

namespace {
constexpr std::string_view kKernelNames[] = {"forward", "central", "sobel", "scharr"};
constexpr std::string_view kBorderNames[] = {"wrap", "clamp"};
constexpr std::string_view kGreenNames[] = {"up", "down"};
using detail::name_of;
using detail::parse_in;

/// 32-bit integer hash (lowbias32 by Chris Wellons): deterministic, no global state.
uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
/// Hash to [-1, 1).
double hash_unit(uint32_t a, uint32_t b, uint32_t c) {
  const uint32_t h = hash32(a * 0x9e3779b9u ^ hash32(b + 0x632be5abu) ^ hash32(c * 0x85ebca6bu + 1u));
  return static_cast<double>(h) / 2147483648.0 - 1.0;
}
}  // namespace

std::string_view to_string(Kernel e) { return name_of(kKernelNames, e); }
std::string_view to_string(Border e) { return name_of(kBorderNames, e); }
std::string_view to_string(Green e) { return name_of(kGreenNames, e); }
bool parse(std::string_view s, Kernel& e) { return parse_in(kKernelNames, s, e); }
bool parse(std::string_view s, Border& e) { return parse_in(kBorderNames, s, e); }
bool parse(std::string_view s, Green& e) { return parse_in(kGreenNames, s, e); }

std::vector<std::array<float, 3>> normals_from_height(const HeightField& hf, const NormalMapOptions& o) {
  const int W = hf.width, H = hf.height;
  if (W < 1 || H < 1 || W > kMaxTextureSize || H > kMaxTextureSize)
    throw Error("normal map: height field size " + std::to_string(W) + "x" + std::to_string(H) +
                " out of range (1 to " + std::to_string(kMaxTextureSize) + " per side)");
  if (hf.h.size() != static_cast<size_t>(W) * static_cast<size_t>(H))
    throw Error("normal map: height field has " + std::to_string(hf.h.size()) + " values, expected " +
                std::to_string(static_cast<size_t>(W) * H));
  const bool wrap = o.border == Border::Wrap;
  auto ix = [&](int x) { return wrap ? ((x % W) + W) % W : std::clamp(x, 0, W - 1); };
  auto iy = [&](int y) { return wrap ? ((y % H) + H) % H : std::clamp(y, 0, H - 1); };
  auto h = [&](int x, int y) -> double { return hf.at(ix(x), iy(y)); };
  std::vector<std::array<float, 3>> out(static_cast<size_t>(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      // dhdx, dhdy: the height gradient along +s and +t (t + 1 = next row = "above").
      double dx = 0.0, dy = 0.0;
      switch (o.kernel) {
        case Kernel::Forward:
          dx = h(x + 1, y) - h(x, y);
          dy = h(x, y + 1) - h(x, y);
          break;
        case Kernel::Central:
          dx = 0.5 * (h(x + 1, y) - h(x - 1, y));
          dy = 0.5 * (h(x, y + 1) - h(x, y - 1));
          break;
        case Kernel::Sobel:
        case Kernel::Scharr: {
          // Smoothing weights (1, 2, 1) or (3, 10, 3), normalised so a ramp of slope k gives k.
          const double e = o.kernel == Kernel::Sobel ? 1.0 : 3.0, m = o.kernel == Kernel::Sobel ? 2.0 : 10.0;
          const double norm = 2.0 * (2.0 * e + m);
          dx = (e * (h(x + 1, y - 1) - h(x - 1, y - 1)) + m * (h(x + 1, y) - h(x - 1, y)) +
                e * (h(x + 1, y + 1) - h(x - 1, y + 1))) /
               norm;
          dy = (e * (h(x - 1, y + 1) - h(x - 1, y - 1)) + m * (h(x, y + 1) - h(x, y - 1)) +
                e * (h(x + 1, y + 1) - h(x + 1, y - 1))) /
               norm;
          break;
        }
      }
      // The book's n = (Hg − Hr, Hg − Ha, 1) / |…|, i.e. (−k dh/ds, −k dh/dt, 1) normalised.
      double nx = -o.scale * dx, ny = -o.scale * dy;
      const double nz = 1.0;
      if (o.green == Green::Down) ny = -ny;
      const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      out[static_cast<size_t>(y) * W + x] = {static_cast<float>(nx / len), static_cast<float>(ny / len),
                                             static_cast<float>(nz / len)};
    }
  return out;
}

Texture2D make_normal_map(const HeightField& hf, const NormalMapOptions& o, Format format, bool mipmaps) {
  if (format != Format::RGB8 && format != Format::RGB16 && format != Format::RGB32F)
    throw Error("normal map: format " + std::string(to_string(format)) + " not supported (rgb8, rgb16 or rgb32f)");
  const auto n = normals_from_height(hf, o);
  std::vector<float> v(n.size() * 3);
  for (size_t i = 0; i < n.size(); ++i)
    for (int c = 0; c < 3; ++c) v[i * 3 + c] = 0.5f * n[i][c] + 0.5f;
  Texture2D t = Texture2D::from_floats(format, hf.width, hf.height, v);
  if (mipmaps) t.generate_mipmaps(MipFilter::NormalAverage);
  return t;
}

HeightField brick_height_field(int size) {
  if (size < 8 || size > kMaxTextureSize)
    throw Error("brick height field: size " + std::to_string(size) + " out of range (8 to " +
                std::to_string(kMaxTextureSize) + ")");
  // Layout in units of the 128-texel original, scaled by size / 128.
  constexpr double kPeriod = 128.0;
  constexpr double kCourse = 16.0;           // 8 courses
  constexpr double kBrick = kPeriod / 3.0;   // 3 bricks per course (42.7 texels): whole bricks tile
  constexpr double kGrooveY0 = 10.0;         // centre line of the first horizontal groove
  constexpr double kMortarHalf = 1.5;        // groove 3 texels wide
  constexpr double kBevel = 2.5;             // bevelled edge
  constexpr double kDepth = 2.5;             // groove depth, texel units at 128
  // Phase of the vertical joints: the course holding rows 58–74 (odd) has joints at x = 10 + k·128/3
  // (10, 52.7, 95.3), the even courses half a brick further. So no joint comes within 10 texels of
  // the spec's probe points uv (0.5, 0.5) and (0, 0.5) (spec §6.3: flat texels at levels 0 and 1).
  constexpr double kPhase = 10.0;
  // Around the probe points (x = 64 and x = 0 ≡ 128, row 64) neither tilt nor pits: those texels
  // must encode exactly the flat normal (128, 128, 255) at levels 0 and 1.
  constexpr double kProbeY = 64.0, kProbeX[2] = {64.0, 0.0}, kQuiet = 6.0;
  const double scale = size / kPeriod;
  struct Cell {
    int course, brick;
    double in_course, in_brick;
  };
  auto locate = [&](double px, double py) {
    Cell c{};
    const double yr = std::fmod(py - kGrooveY0 + kPeriod, kPeriod);  // groove lines at yr = 16 k
    c.course = static_cast<int>(std::floor(yr / kCourse));
    c.in_course = yr - c.course * kCourse;
    const double offset = kPhase + ((c.course % 2) ? 0.0 : kBrick / 2.0);
    const double xr = std::fmod(px - offset + 2.0 * kPeriod, kPeriod);
    c.brick = std::min(2, static_cast<int>(std::floor(xr / kBrick)));
    c.in_brick = xr - c.brick * kBrick;
    return c;
  };
  const Cell probe0 = locate(kProbeX[0], kProbeY), probe1 = locate(kProbeX[1], kProbeY);
  auto circular = [&](double a, double b) {
    const double d = std::fabs(std::fmod(a - b + 2.0 * kPeriod, kPeriod));
    return std::min(d, kPeriod - d);
  };
  HeightField hf;
  hf.width = hf.height = size;
  hf.h.resize(static_cast<size_t>(size) * size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double px = (x + 0.5) / scale, py = (y + 0.5) / scale;
      const Cell c = locate(px, py);
      const double dy = std::min(c.in_course, kCourse - c.in_course);
      const double dx = std::min(c.in_brick, kBrick - c.in_brick);
      const double d = std::min(dx, dy);  // distance to the nearest mortar line
      double height;
      if (d <= kMortarHalf) {
        height = -kDepth;
      } else if (d < kMortarHalf + kBevel) {
        const double u = (d - kMortarHalf) / kBevel;  // 0 at the groove, 1 on the face
        height = -kDepth * (1.0 - u * u * (3.0 - 2.0 * u));
      } else {
        height = 0.0;
      }
      // Mild per-brick tilt (about half the bricks) and sparse pits on the brick faces, from a
      // fixed hash: the rest of the face stays flat, as in the Toolkit's map.
      const auto id = static_cast<uint32_t>(c.course * 3 + c.brick);
      const double face = d <= kMortarHalf ? 0.0 : std::min(1.0, (d - kMortarHalf) / kBevel);
      const bool probe_brick = c.course == probe0.course && (c.brick == probe0.brick || c.brick == probe1.brick);
      const bool quiet = std::fabs(py - kProbeY) <= kQuiet &&
                         (circular(px, kProbeX[0]) <= kQuiet || circular(px, kProbeX[1]) <= kQuiet);
      const bool tilted = !probe_brick && hash_unit(id, 0, 5) > 0.0;
      const double tilt_x = tilted ? 0.012 * hash_unit(id, 1, 7) : 0.0;
      const double tilt_y = tilted ? 0.025 * hash_unit(id, 2, 7) : 0.0;
      const double cx = c.in_brick - kBrick / 2.0, cy = c.in_course - kCourse / 2.0;
      const double pit = !quiet && hash_unit(static_cast<uint32_t>(x), static_cast<uint32_t>(y), 3) > 0.8
                             ? -0.3 * (1.0 + hash_unit(static_cast<uint32_t>(x), static_cast<uint32_t>(y), 4))
                             : 0.0;
      height += face * (tilt_x * cx + tilt_y * cy + pit);
      hf.h[static_cast<size_t>(y) * size + x] = static_cast<float>(height * scale);
    }
  return hf;
}

}  // namespace tex
