// Textures: texel storage for 2D and cube textures, their formats and mip chains.
//
// CONTRACT (other folders code against this header; extend it, do not break it):
//   - Level rows are stored as GL uploads them: row 0 is t = 0 (the bottom of an image file).
//   - Texel values decode by the UNORM rules (byte / 255, u16 / 65535) or as float.
//   - Construction validates sizes (1 … 16384 per side, data size matching) and throws tex::Error
//     with a one-line message; nothing else in this folder aborts on bad input.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tex {

/// Every error this folder reports: one line, naming the input.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Format : uint8_t { R8, RG8, RGB8, RGBA8, RGB16, RGBA16, R32F, RGB32F, RGBA32F };
int channels(Format);
int bytes_per_texel(Format);
/// Bytes per channel: 1 (UNORM8), 2 (UNORM16) or 4 (float).
int bytes_per_channel(Format);
inline bool is_float(Format f) { return f == Format::R32F || f == Format::RGB32F || f == Format::RGBA32F; }
std::string_view to_string(Format);
bool parse(std::string_view, Format&);

inline constexpr int kMaxTextureSize = 16384;

struct Level {
  int width = 0, height = 0;
  std::vector<uint8_t> data;  ///< width * height * bytes_per_texel, row 0 first (t = 0)
};

/// Internal to textures/ (the samplers' fast path): for every level slot (face * 16 + level; a 2D
/// texture uses slots 0 … 15) where its packed() texels start and its size, as arrays a SIMD gather
/// can index with a per-lane slot number. Built with the packed texels; all zero when those are empty.
struct PackedLevels {
  static constexpr int kSlots = 6 * 16;
  alignas(64) int32_t off[kSlots] = {};
  alignas(64) int32_t w[kSlots] = {};
  alignas(64) int32_t h[kSlots] = {};
  alignas(64) float fw[kSlots] = {};
  alignas(64) float fh[kSlots] = {};
  alignas(64) float iw[kSlots] = {};  ///< 1 / width: exact, used only for power-of-two sizes
  alignas(64) float ih[kSlots] = {};
  /// off[16 * f] for faces f = 0 … 5 (then zeros): each face's level 0, as one 16-lane table.
  alignas(64) int32_t face0[16] = {};
  bool pow2 = true;  ///< every level's width and height is a power of two
  void set(int slot, int64_t offset, int width, int height);
};

/// How a mip chain is made from level 0.
enum class MipFilter : uint8_t {
  Box,              ///< average of the 2x2 (or 2x1 / 1x2 for non-square, odd sizes clamp) footprint
  NormalAverage,    ///< expand, average, renormalize, range-compress (for normal maps)
};

class Texture2D {
 public:
  Texture2D() = default;
  /// Level 0 from raw texel bytes in `format`.
  Texture2D(Format format, int width, int height, std::vector<uint8_t> data);
  /// Level 0 from float values (channels(format) per texel, row 0 = t = 0), encoded into `format`
  /// with round-to-nearest for UNORM formats.
  static Texture2D from_floats(Format format, int width, int height, const std::vector<float>& values);

  /// Replace levels 1… with a chain down to 1x1 made from level 0 by `filter`.
  void generate_mipmaps(MipFilter filter = MipFilter::Box);
  /// Replace the whole chain with given levels (each half the previous size, rounded down, at least
  /// 1). A chain may stop before 1x1: sampling then uses the last given level as the maximum level.
  void set_levels(std::vector<Level> levels);

  Format format() const { return format_; }
  int width(int level = 0) const { return levels_.at(level).width; }
  int height(int level = 0) const { return levels_.at(level).height; }
  int levels() const { return static_cast<int>(levels_.size()); }
  const Level& level(int i) const { return levels_.at(i); }
  /// Texel (x, y) of a level decoded to float RGBA (missing channels: 0, 0, 1 as GL: G=B=0, A=1).
  std::array<float, 4> texel(int level, int x, int y) const;

  /// Internal to textures/ (the samplers' fast path): for RGB8 and RGBA8, every level's texels as
  /// one uint32 each (r | g << 8 | b << 16 | a << 24, a = 255 for RGB8), levels one after another
  /// (level l starts at packed_offset(l)), then one zero uint32 of padding (so a 64-bit load at
  /// the last texel stays in bounds: size() is the texel count + 1); empty for other formats or
  /// above 2^31 texels in all.
  const std::vector<uint32_t>& packed() const { return packed_; }
  int64_t packed_offset(int level) const { return packed_offset_[static_cast<size_t>(level)]; }
  /// The packed levels' offsets and sizes in slots 0 … levels() − 1 (see PackedLevels).
  const PackedLevels& packed_levels() const { return packed_levels_; }
  /// Internal (fast path): for RGB8 with at most kMaxPlaneTexels packed texels, those texels
  /// decoded (byte / 255.0f) into three planes of floats: channel c of packed()[i] is
  /// unorm_planes()[c * packed().size() + i]. Empty otherwise (and in a TextureCube's faces: the
  /// cube keeps its own).
  const std::vector<float>& unorm_planes() const { return planes_; }
  static constexpr int64_t kMaxPlaneTexels = int64_t{1} << 20;  ///< 12 MiB of planes

 private:
  friend class TextureCube;
  void repack();
  Format format_ = Format::RGBA8;
  std::vector<Level> levels_;
  std::vector<uint32_t> packed_;
  std::vector<float> planes_;
  std::array<int64_t, 16> packed_offset_{};
  PackedLevels packed_levels_{};
};

/// Faces in GL order: +X, −X, +Y, −Y, +Z, −Z. Every face square and of one size.
enum class CubeFace : uint8_t { PosX, NegX, PosY, NegY, PosZ, NegZ };
std::string_view to_string(CubeFace);  ///< "px", "nx", "py", "ny", "pz", "nz"
std::string_view to_string(MipFilter);  ///< "box", "normal_average"
bool parse(std::string_view, MipFilter&);

class TextureCube {
 public:
  TextureCube() = default;
  /// Throws tex::Error unless the six faces are square, of one size, format and level count.
  explicit TextureCube(std::array<Texture2D, 6> faces);
  const Texture2D& face(CubeFace f) const { return faces_[static_cast<int>(f)]; }
  const Texture2D& face(int f) const { return faces_.at(f); }
  int size() const { return faces_[0].width(); }
  Format format() const { return faces_[0].format(); }

  /// Internal (fast path): the six faces' packed() texels one after another (without the faces'
  /// padding), then one zero uint32 of padding as Texture2D::packed(); face f level l starts at
  /// packed_offset(f, l). Empty unless every face has them and the total fits in 2^31 texels.
  const std::vector<uint32_t>& packed() const { return packed_; }
  int64_t packed_offset(int face, int level) const { return packed_offset_[static_cast<size_t>(face * 16 + level)]; }
  /// Slot face * 16 + level of every face's levels (see PackedLevels).
  const PackedLevels& packed_levels() const { return packed_levels_; }
  /// Internal (fast path): Texture2D::unorm_planes() of packed().
  const std::vector<float>& unorm_planes() const { return planes_; }

 private:
  std::array<Texture2D, 6> faces_;
  std::vector<uint32_t> packed_;
  std::vector<float> planes_;
  std::array<int64_t, 6 * 16> packed_offset_{};
  PackedLevels packed_levels_{};
};

}  // namespace tex
