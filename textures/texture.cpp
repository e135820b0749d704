// Texel storage: formats, validation, mip chain generation, cube textures, enum names.
#include "textures/texture.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "textures/texel_codec.h"

namespace tex {

namespace {

struct FormatInfo {
  Format format;
  std::string_view name;
  int channels;
  int bytes_per_channel;
};
constexpr FormatInfo kFormats[] = {
    {Format::R8, "r8", 1, 1},         {Format::RG8, "rg8", 2, 1},       {Format::RGB8, "rgb8", 3, 1},
    {Format::RGBA8, "rgba8", 4, 1},   {Format::RGB16, "rgb16", 3, 2},   {Format::RGBA16, "rgba16", 4, 2},
    {Format::R32F, "r32f", 1, 4},     {Format::RGB32F, "rgb32f", 3, 4}, {Format::RGBA32F, "rgba32f", 4, 4},
};

const FormatInfo& info(Format f) {
  const auto i = static_cast<size_t>(f);
  if (i >= std::size(kFormats)) throw Error("texture: unknown format " + std::to_string(i));
  return kFormats[i];
}

void check_size(const char* what, int w, int h) {
  if (w < 1 || w > kMaxTextureSize || h < 1 || h > kMaxTextureSize)
    throw Error(std::string(what) + ": size " + std::to_string(w) + "x" + std::to_string(h) +
                " out of range (1 to " + std::to_string(kMaxTextureSize) + " per side)");
}

size_t level_bytes(Format f, int w, int h) {
  return static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(bytes_per_texel(f));
}

// One level down from `src`: footprint 2x2, or 2x1 / 1x2 where a side is already 1; an odd side's
// last texel of the destination takes its footprint clamped to the source (so it averages one
// column or row twice less, i.e. the footprint is the clamped pair).
Level downsample(Format format, const Level& src, MipFilter filter) {
  Level dst;
  dst.width = std::max(1, src.width / 2);
  dst.height = std::max(1, src.height / 2);
  const int nc = channels(format);
  const int bpt = bytes_per_texel(format);
  dst.data.assign(level_bytes(format, dst.width, dst.height), 0);
  for (int y = 0; y < dst.height; ++y) {
    const int y0 = std::min(2 * y, src.height - 1), y1 = std::min(2 * y + 1, src.height - 1);
    for (int x = 0; x < dst.width; ++x) {
      const int x0 = std::min(2 * x, src.width - 1), x1 = std::min(2 * x + 1, src.width - 1);
      // The footprint: distinct texels only (a side of 1 gives a 2x1 / 1x2 / 1x1 footprint).
      int xs[2] = {x0, x1}, ys[2] = {y0, y1};
      const int nx = x1 != x0 ? 2 : 1, ny = y1 != y0 ? 2 : 1;
      double sum[4] = {0, 0, 0, 0};
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const uint8_t* p = src.data.data() + (static_cast<size_t>(ys[j]) * src.width + xs[i]) * bpt;
          for (int c = 0; c < nc; ++c) {
            const double v = detail::load_channel(format, p, c);
            sum[c] += (filter == MipFilter::NormalAverage && c < 3) ? 2.0 * v - 1.0 : v;
          }
        }
      const double count = nx * ny;
      for (int c = 0; c < nc; ++c) sum[c] /= count;
      if (filter == MipFilter::NormalAverage && nc >= 3) {
        const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
        if (len > 0.0) {
          for (int c = 0; c < 3; ++c) sum[c] /= len;
        } else {
          sum[0] = 0.0, sum[1] = 0.0, sum[2] = 1.0;
        }
        for (int c = 0; c < 3; ++c) sum[c] = 0.5 * sum[c] + 0.5;
      }
      uint8_t* q = dst.data.data() + (static_cast<size_t>(y) * dst.width + x) * bpt;
      for (int c = 0; c < nc; ++c) detail::store_channel(format, q, c, sum[c]);
    }
  }
  return dst;
}

}  // namespace

int channels(Format f) { return info(f).channels; }
int bytes_per_channel(Format f) { return info(f).bytes_per_channel; }
int bytes_per_texel(Format f) { return info(f).channels * info(f).bytes_per_channel; }
std::string_view to_string(Format f) { return info(f).name; }
bool parse(std::string_view s, Format& f) {
  for (const auto& i : kFormats)
    if (i.name == s) {
      f = i.format;
      return true;
    }
  return false;
}

std::string_view to_string(CubeFace f) {
  constexpr std::string_view names[] = {"px", "nx", "py", "ny", "pz", "nz"};
  const auto i = static_cast<size_t>(f);
  return i < 6 ? names[i] : "unknown";
}
std::string_view to_string(MipFilter f) { return f == MipFilter::Box ? "box" : "normal_average"; }
bool parse(std::string_view s, MipFilter& f) {
  if (s == "box") f = MipFilter::Box;
  else if (s == "normal_average") f = MipFilter::NormalAverage;
  else return false;
  return true;
}

const float* detail::srgb_to_linear_table() {
  static const auto table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table.data();
}

Texture2D::Texture2D(Format format, int width, int height, std::vector<uint8_t> data) : format_(format) {
  (void)info(format);
  check_size("texture", width, height);
  if (data.size() != level_bytes(format, width, height))
    throw Error("texture: " + std::to_string(data.size()) + " bytes of data for a " + std::to_string(width) +
                "x" + std::to_string(height) + " " + std::string(to_string(format)) + " texture (expected " +
                std::to_string(level_bytes(format, width, height)) + ")");
  levels_.push_back(Level{width, height, std::move(data)});
  repack();
}

void PackedLevels::set(int slot, int64_t offset, int width, int height) {
  off[slot] = static_cast<int32_t>(offset);
  if (slot % 16 == 0) face0[slot / 16] = off[slot];
  w[slot] = width;
  h[slot] = height;
  fw[slot] = static_cast<float>(width);
  fh[slot] = static_cast<float>(height);
  iw[slot] = 1.0f / fw[slot];
  ih[slot] = 1.0f / fh[slot];
  pow2 = pow2 && (width & (width - 1)) == 0 && (height & (height - 1)) == 0;
}

namespace {
/// Texture2D::unorm_planes() of packed RGB8 texels (none above kMaxPlaneTexels).
std::vector<float> unorm_planes_of(const std::vector<uint32_t>& packed) {
  const size_t n = packed.size();
  if (n == 0 || static_cast<int64_t>(n) > Texture2D::kMaxPlaneTexels) return {};
  std::vector<float> planes(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      planes[static_cast<size_t>(c) * n + i] = static_cast<float>((packed[i] >> (8 * c)) & 255u) / 255.0f;
  return planes;
}
}  // namespace

void Texture2D::repack() {
  planes_.clear();
  packed_.clear();
  packed_offset_.fill(0);
  packed_levels_ = PackedLevels{};
  if (format_ != Format::RGB8 && format_ != Format::RGBA8) return;
  const int nl = std::min<int>(static_cast<int>(levels_.size()), static_cast<int>(packed_offset_.size()));
  int64_t total = 0;
  for (int l = 0; l < nl; ++l) total += static_cast<int64_t>(levels_[l].width) * levels_[l].height;
  if (total >= (int64_t{1} << 31)) return;
  packed_.resize(static_cast<size_t>(total) + 1);  // + 1: the zero pad after the last texel
  const int nc = channels(format_);
  int64_t off = 0;
  for (int l = 0; l < nl; ++l) {
    packed_offset_[static_cast<size_t>(l)] = off;
    const Level& lv = levels_[l];
    packed_levels_.set(l, off, lv.width, lv.height);
    const size_t count = static_cast<size_t>(lv.width) * static_cast<size_t>(lv.height);
    const uint8_t* p = lv.data.data();
    for (size_t i = 0; i < count; ++i, p += nc) {
      const uint32_t a = nc == 4 ? p[3] : 255u;
      packed_[static_cast<size_t>(off) + i] = uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | a << 24;
    }
    off += static_cast<int64_t>(count);
  }
  if (format_ == Format::RGB8) planes_ = unorm_planes_of(packed_);
}

Texture2D Texture2D::from_floats(Format format, int width, int height, const std::vector<float>& values) {
  (void)info(format);
  check_size("texture", width, height);
  const int nc = channels(format);
  const size_t expected = static_cast<size_t>(width) * static_cast<size_t>(height) * static_cast<size_t>(nc);
  if (values.size() != expected)
    throw Error("texture: " + std::to_string(values.size()) + " values for a " + std::to_string(width) + "x" +
                std::to_string(height) + " " + std::string(to_string(format)) + " texture (expected " +
                std::to_string(expected) + ")");
  std::vector<uint8_t> data(level_bytes(format, width, height));
  const int bpt = bytes_per_texel(format);
  for (size_t i = 0; i < expected / nc; ++i)
    for (int c = 0; c < nc; ++c) detail::store_channel(format, data.data() + i * bpt, c, values[i * nc + c]);
  return Texture2D(format, width, height, std::move(data));
}

void Texture2D::generate_mipmaps(MipFilter filter) {
  if (levels_.empty()) throw Error("texture: generate_mipmaps on an empty texture");
  levels_.resize(1);
  while (levels_.back().width > 1 || levels_.back().height > 1)
    levels_.push_back(downsample(format_, levels_.back(), filter));
  repack();
}

void Texture2D::set_levels(std::vector<Level> levels) {
  if (levels.empty()) throw Error("texture: set_levels with no levels");
  for (size_t i = 0; i < levels.size(); ++i) {
    const Level& l = levels[i];
    check_size(("texture level " + std::to_string(i)).c_str(), l.width, l.height);
    if (i > 0) {
      if (levels[i - 1].width == 1 && levels[i - 1].height == 1)
        throw Error("texture: level " + std::to_string(i) + " follows a 1x1 level");
      const int ew = std::max(1, levels[i - 1].width / 2), eh = std::max(1, levels[i - 1].height / 2);
      if (l.width != ew || l.height != eh)
        throw Error("texture: level " + std::to_string(i) + " is " + std::to_string(l.width) + "x" +
                    std::to_string(l.height) + ", expected " + std::to_string(ew) + "x" + std::to_string(eh));
    }
    if (l.data.size() != level_bytes(format_, l.width, l.height))
      throw Error("texture: level " + std::to_string(i) + " has " + std::to_string(l.data.size()) +
                  " bytes, expected " + std::to_string(level_bytes(format_, l.width, l.height)));
  }
  levels_ = std::move(levels);
  repack();
}

std::array<float, 4> Texture2D::texel(int level, int x, int y) const {
  if (level < 0 || level >= levels())
    throw Error("texture: level " + std::to_string(level) + " of a texture with " + std::to_string(levels()) +
                " levels");
  const Level& l = levels_[level];
  if (x < 0 || x >= l.width || y < 0 || y >= l.height)
    throw Error("texture: texel (" + std::to_string(x) + ", " + std::to_string(y) + ") outside level " +
                std::to_string(level));
  std::array<float, 4> r{0.0f, 0.0f, 0.0f, 1.0f};
  const uint8_t* p = l.data.data() + (static_cast<size_t>(y) * l.width + x) * bytes_per_texel(format_);
  for (int c = 0; c < channels(format_); ++c) r[c] = detail::load_channel(format_, p, c);
  return r;
}

TextureCube::TextureCube(std::array<Texture2D, 6> faces) : faces_(std::move(faces)) {
  for (int f = 0; f < 6; ++f) {
    const Texture2D& t = faces_[f];
    const std::string name(to_string(static_cast<CubeFace>(f)));
    if (t.levels() == 0) throw Error("cube texture: face " + name + " is empty");
    if (t.width() != t.height())
      throw Error("cube texture: face " + name + " is " + std::to_string(t.width()) + "x" +
                  std::to_string(t.height()) + ", not square");
    if (t.width() != faces_[0].width() || t.format() != faces_[0].format() || t.levels() != faces_[0].levels())
      throw Error("cube texture: face " + name + " differs from face px in size, format or level count");
  }
  int64_t total = 0;
  for (const Texture2D& t : faces_) {
    if (t.packed().empty()) return;
    total += static_cast<int64_t>(t.packed().size()) - 1;  // the face's texels, less its pad
  }
  if (total >= (int64_t{1} << 31)) return;
  packed_.reserve(static_cast<size_t>(total) + 1);
  for (int f = 0; f < 6; ++f) {
    const int64_t base = static_cast<int64_t>(packed_.size());
    for (int l = 0; l < std::min(faces_[f].levels(), 16); ++l) {
      packed_offset_[static_cast<size_t>(f * 16 + l)] = base + faces_[f].packed_offset(l);
      packed_levels_.set(f * 16 + l, base + faces_[f].packed_offset(l), faces_[f].width(l), faces_[f].height(l));
    }
    packed_.insert(packed_.end(), faces_[f].packed().begin(), faces_[f].packed().end() - 1);
  }
  packed_.push_back(0);  // the zero pad after the last texel (see packed())
  for (Texture2D& f : faces_) std::vector<float>().swap(f.planes_);  // the cube's planes replace them
  if (format() == Format::RGB8) planes_ = unorm_planes_of(packed_);
}

}  // namespace tex
