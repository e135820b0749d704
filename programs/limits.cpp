// The memory estimate of a run (programs/limits.h).
#include "programs/limits.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "textures/image_io.h"

namespace cgprog {

namespace {

constexpr uint64_t kGiB = uint64_t(1) << 30;

uint64_t pixels(const Scene& s) { return uint64_t(s.width) * uint64_t(s.height); }

/// A level and its mip chain: at most 4/3 of the level.
uint64_t with_mips(uint64_t level_bytes, bool mipmaps) { return mipmaps ? level_bytes + level_bytes / 3 + 64 : level_bytes; }

/// The samplers' copies of `texels` texels in `format` (Texture2D::packed() with its pad texel,
/// unorm_planes()).
uint64_t fast_path_bytes(uint64_t texels, tex::Format format) {
  if (format != tex::Format::RGB8 && format != tex::Format::RGBA8) return 0;
  const bool planes = format == tex::Format::RGB8 && texels + 1 <= uint64_t(tex::Texture2D::kMaxPlaneTexels);
  return (texels + 1) * (planes ? 4 + 12 : 4);
}

/// A 2D texture's peak while it is built: the source values (image pixels as float and as read,
/// or the procedural height field and normals) plus the texels with their mip chain and the
/// samplers' copies of them.
uint64_t texture_bytes(const Texture2DSpec& t) {
  const uint64_t bpt = static_cast<uint64_t>(tex::bytes_per_texel(t.format));
  const auto texels = [&](uint64_t n) { return with_mips(n * bpt, t.mipmaps) + fast_path_bytes(with_mips(n, t.mipmaps), t.format); };
  if (t.source == "brick" || t.source == "decal-checker") {
    const uint64_t n = uint64_t(t.size) * uint64_t(t.size);
    return n * (4 + 12 + 16) + texels(n);  // heights, normals, floats; texels
  }
  const tex::ImageInfo info = tex::read_image_info(t.path, tex::kTextureReadLimits);
  const uint64_t n = uint64_t(info.width) * uint64_t(info.height), c = static_cast<uint64_t>(info.channels);
  return n * (c * 4 + c * 2 + 16 + 12) + texels(n);  // float + raw pixels, floats, normals
}

/// Vertices and triangles of the scene's geometry (an OBJ file: an upper estimate from its size,
/// one vertex and two triangles per 8 bytes of text).
void mesh_counts(const Geometry& g, uint64_t& vertices, uint64_t& triangles) {
  const uint64_t rings = static_cast<uint64_t>(std::max(g.rings, 1)), sides = static_cast<uint64_t>(std::max(g.sides, 1));
  if (g.shape == "torus") {
    vertices = (2 * sides + 4) * rings;
    triangles = 2 * (sides + 2) * rings;
  } else if (g.shape == "sphere") {
    vertices = (rings + 1) * (sides + 1);
    triangles = 2 * rings * sides;
  } else if (g.shape == "obj") {
    std::error_code ec;
    const uint64_t size = std::filesystem::file_size(g.obj_path, ec);
    vertices = ec ? 0 : size / 8;
    triangles = 2 * vertices;
  } else {
    vertices = 6 * 4;  // wall, room: at most six quads
    triangles = 6 * 2;
  }
}

}  // namespace

uint64_t MemoryEstimate::total() const {
  uint64_t sum = 0;
  for (const auto& i : items) sum += i.bytes;
  return sum;
}

std::string MemoryEstimate::summary() const {
  std::vector<Item> sorted = items;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Item& a, const Item& b) { return a.bytes > b.bytes; });
  std::string out = format_bytes(total()) + ":";
  for (size_t i = 0; i < sorted.size() && i < 4; ++i) out += (i ? ", " : " ") + sorted[i].what + " " + format_bytes(sorted[i].bytes);
  if (sorted.size() > 4) out += ", ...";
  return out;
}

MemoryEstimate estimate_memory(const Scene& s, const RenderOptions& opts, bool writes_image, bool dump_file) {
  MemoryEstimate e;
  auto add = [&](std::string what, uint64_t bytes) {
    if (bytes > 0) e.items.push_back({std::move(what), bytes});
  };
  const uint64_t n = pixels(s);
  add("colour buffer", n * 4);
  if (opts.float_color) add("float colour buffer", n * 16);
  if (s.depth_test) add("depth buffer", n * 4);
  uint64_t dumps = 0;
  for (const auto& d : opts.dumps) {
    const uint64_t bytes = n * (d == "depth" ? 4 : 16);  // a varying or recorded value: up to 4 floats
    add("dump '" + d + "'", bytes);
    dumps += bytes;
  }
  if (writes_image) add(opts.float_color ? "EXR encoding" : "PNG encoding", n * (opts.float_color ? 32 : 8));
  if (dump_file) add("dump file encoding", 2 * (dumps + n * 16));  // interleaved + encoded, colour layer included
  for (auto& item : renderer_memory(s).items) e.items.push_back(std::move(item));
  return e;
}

MemoryEstimate renderer_memory(const Scene& s) {
  MemoryEstimate e;
  auto add = [&](std::string what, uint64_t bytes) {
    if (bytes > 0) e.items.push_back({std::move(what), bytes});
  };
  add("normalMap texture", texture_bytes(s.normal_map));
  if (s.decal) add("decal texture", texture_bytes(*s.decal));
  const CubeSpec& c = s.normalize_cube;
  if (c.method == tex::NormalizeMethod::CubeMap) {
    const uint64_t face = uint64_t(c.size) * uint64_t(c.size), texels = 6 * with_mips(face, c.mipmaps);
    // The faces' texels, and their packed copies in the faces and in the cube with its planes.
    const uint64_t copies = c.format == tex::Format::RGB8 || c.format == tex::Format::RGBA8 ? 4 * (texels + 6) : 0;
    add("normalization cube", 6 * with_mips(face * static_cast<uint64_t>(tex::bytes_per_texel(c.format)), c.mipmaps) +
                                  copies + fast_path_bytes(texels, c.format));
  }
  uint64_t vertices = 0, triangles = 0;
  mesh_counts(s.geometry, vertices, triangles);
  // Mesh attributes (~52 B), vertex inputs and outputs (~128 B) per vertex; indices, setup and
  // bins (~96 B) per triangle.
  add("mesh", vertices * 180 + triangles * 108);
  return e;
}

uint64_t default_memory_limit() {
  uint64_t limit = 8 * kGiB;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) limit = std::min(limit, uint64_t(pages) * uint64_t(page) / 4 * 3);
  // A container's memory limit (cgroup v2), when it has one.
  std::ifstream cg("/sys/fs/cgroup/memory.max");
  uint64_t cg_max = 0;
  if (cg >> cg_max && cg_max > 0) limit = std::min(limit, cg_max / 4 * 3);
  return limit;
}

bool parse_byte_size(const std::string& text, uint64_t& bytes) {
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || p == begin || !std::isfinite(value) || value < 0) return false;
  std::string unit(p, end);
  for (char& ch : unit) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  double scale = 1;
  if (!unit.empty() && unit != "B") {
    const std::string prefixes = "KMGT";
    const auto k = prefixes.find(unit[0]);
    const std::string rest = unit.substr(1);
    if (k == std::string::npos || !(rest.empty() || rest == "B" || rest == "IB")) return false;
    scale = std::ldexp(1.0, 10 * static_cast<int>(k + 1));
  }
  const double b = value * scale;
  if (b >= 9.2e18) return false;
  bytes = static_cast<uint64_t>(b);
  return true;
}

std::string format_bytes(uint64_t bytes) {
  static const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 6) v /= 1024, ++u;
  char buf[32];
  if (u == 0) std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
  else std::snprintf(buf, sizeof buf, "%.1f %s", v, kUnits[u]);
  return buf;
}

void check_memory(const MemoryEstimate& estimate, uint64_t limit) {
  if (limit == 0 || estimate.total() <= limit) return;
  throw SceneError("needs about " + estimate.summary() + "; more than the memory limit of " + format_bytes(limit) +
                   " (--max-memory SIZE raises it; see programs/CLI.md)");
}

}  // namespace cgprog
