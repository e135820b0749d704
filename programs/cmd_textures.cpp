// cgpipe normalmap / cubemap / sample: the textures/ library on the command line.
#include "programs/cmd_textures.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "textures/image_io.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler.h"

namespace cgprog {

namespace {

std::string lower_ext(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

template <class E>
E parse_or_usage(const std::string& cmd, const char* option, const std::string& value) {
  E e{};
  if (!tex::parse(value, e)) throw CommandError(kExitUsage, cmd, std::string("bad ") + option + " '" + value + "'");
  return e;
}

/// Runs `f`, turning a tex::Error into a CommandError with `code`.
template <class F>
auto guarded(const std::string& cmd, int code, F&& f) {
  try {
    return f();
  } catch (const CommandError&) {
    throw;
  } catch (const tex::Error& e) {
    throw CommandError(code, cmd, e.what());
  }
}

/// Writes a texture level's texels (row 0 = t = 0 = bottom of the file) as PNG or EXR by extension.
void write_level(const std::string& cmd, const std::string& path, tex::Format format, int w, int h,
                 const std::vector<uint8_t>& data, bool bottom_up) {
  const std::string ext = lower_ext(path);
  const int nc = tex::channels(format);
  const size_t n = static_cast<size_t>(w) * h * nc;
  if (ext == "png") {
    if (tex::bytes_per_channel(format) == 1) {
      guarded(cmd, kExitIO, [&] { tex::write_png8(path, w, h, nc, data.data(), bottom_up); });
    } else if (tex::bytes_per_channel(format) == 2) {
      std::vector<uint16_t> v(n);
      std::memcpy(v.data(), data.data(), n * 2);
      guarded(cmd, kExitIO, [&] { tex::write_png16(path, w, h, nc, v.data(), bottom_up); });
    } else {
      throw CommandError(kExitUsage, cmd, "format " + std::string(tex::to_string(format)) + " needs an .exr output");
    }
    return;
  }
  if (ext != "exr") throw CommandError(kExitUsage, cmd, "output '" + path + "' must end in .png or .exr");
  std::vector<float> f(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = data.data() + i * tex::bytes_per_channel(format);
    if (tex::bytes_per_channel(format) == 1) {
      f[i] = static_cast<float>(*p) / 255.0f;
    } else if (tex::bytes_per_channel(format) == 2) {
      uint16_t u;
      std::memcpy(&u, p, 2);
      f[i] = static_cast<float>(u) / 65535.0f;
    } else {
      std::memcpy(&f[i], p, 4);
    }
  }
  static const char* kNames[] = {"R", "G", "B", "A"};
  const std::vector<std::string> names(kNames, kNames + nc);
  guarded(cmd, kExitIO, [&] { tex::write_exr(path, w, h, {{"", names, f.data()}}, bottom_up); });
}

// ---- normalmap --------------------------------------------------------------------------------

struct NormalMapArgs {
  std::string in, out, kernel = "forward", wrap = "wrap", green = "up", channel = "", format = "rgb8";
  float scale = 1.0f;
};

void run_normalmap(const NormalMapArgs& a) {
  const std::string cmd = "normalmap";
  tex::NormalMapOptions o;
  o.kernel = parse_or_usage<tex::Kernel>(cmd, "--kernel", a.kernel);
  o.border = parse_or_usage<tex::Border>(cmd, "--wrap", a.wrap);
  o.green = parse_or_usage<tex::Green>(cmd, "--green", a.green);
  o.scale = a.scale;
  if (!std::isfinite(a.scale)) throw CommandError(kExitUsage, cmd, "bad --scale");
  const auto format = parse_or_usage<tex::Format>(cmd, "--format", a.format);
  if (format != tex::Format::RGB8 && format != tex::Format::RGB16 && format != tex::Format::RGB32F)
    throw CommandError(kExitUsage, cmd, "--format must be rgb8, rgb16 or rgb32f");
  const std::string ext = lower_ext(a.out);
  if (ext != "png" && ext != "exr") throw CommandError(kExitUsage, cmd, "output '" + a.out + "' must end in .png or .exr");
  const tex::ImageData img = guarded(cmd, kExitInput, [&] { return tex::read_image(a.in, tex::kTextureReadLimits); });
  // Channel: a number, r/g/b/a, or luminance (Rec. 709 weights); default luminance for 3+ channels.
  int ch = -1;
  const std::string c = a.channel.empty() ? (img.channels >= 3 ? "luminance" : "0") : a.channel;
  if (c == "r") ch = 0;
  else if (c == "g") ch = 1;
  else if (c == "b") ch = 2;
  else if (c == "a") ch = 3;
  else if (c != "luminance") {
    try {
      size_t used = 0;
      ch = std::stoi(c, &used);
      if (used != c.size()) throw std::invalid_argument(c);
    } catch (const std::exception&) {
      throw CommandError(kExitUsage, cmd, "bad --channel '" + c + "'");
    }
  }
  if (c == "luminance" && img.channels < 3) throw CommandError(kExitUsage, cmd, "luminance needs 3 channels");
  if (ch >= img.channels || (c != "luminance" && ch < 0))
    throw CommandError(kExitUsage, cmd, "channel " + c + " not in '" + a.in + "' (" + std::to_string(img.channels) + " channels)");
  tex::HeightField hf;
  hf.width = img.width;
  hf.height = img.height;
  hf.h.resize(static_cast<size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const int row = img.height - 1 - y;  // file row 0 is the top, t = 1
      const float v = ch >= 0 ? img.at(x, row, ch)
                              : 0.2126f * img.at(x, row, 0) + 0.7152f * img.at(x, row, 1) + 0.0722f * img.at(x, row, 2);
      hf.h[static_cast<size_t>(y) * img.width + x] = v;
    }
  const tex::Texture2D t = guarded(cmd, kExitInput, [&] { return tex::make_normal_map(hf, o, format, false); });
  write_level(cmd, a.out, format, t.width(), t.height(), t.level(0).data, true);
}

// ---- cubemap ----------------------------------------------------------------------------------

struct CubeMapArgs {
  std::string out, format = "rgb8", encoding = "toolkit", layout = "cross";
  int size = 32;
};

void run_cubemap(const CubeMapArgs& a) {
  const std::string cmd = "cubemap";
  const auto format = parse_or_usage<tex::Format>(cmd, "--format", a.format);
  const auto encoding = parse_or_usage<tex::CubeEncoding>(cmd, "--encoding", a.encoding);
  if (a.layout != "cross" && a.layout != "layers") throw CommandError(kExitUsage, cmd, "bad --layout '" + a.layout + "'");
  const tex::TextureCube cube =
      guarded(cmd, kExitUsage, [&] { return tex::make_normalization_cube(a.size, format, encoding); });
  const int N = a.size, bpt = tex::bytes_per_texel(format);
  if (a.layout == "layers") {
    if (lower_ext(a.out) != "exr") throw CommandError(kExitUsage, cmd, "--layout layers needs an .exr output");
    std::vector<std::vector<float>> data(6);
    std::vector<tex::ExrLayer> layers;
    for (int f = 0; f < 6; ++f) {
      const auto& face = cube.face(f);
      data[f].resize(static_cast<size_t>(N) * N * 3);
      for (int y = 0; y < N; ++y)
        for (int x = 0; x < N; ++x) {
          const auto v = face.texel(0, x, y);
          for (int c = 0; c < 3; ++c) data[f][(static_cast<size_t>(y) * N + x) * 3 + c] = v[c];
        }
      layers.push_back({std::string(tex::to_string(static_cast<tex::CubeFace>(f))), {"R", "G", "B"}, data[f].data()});
    }
    // Face rows top first: row 0 of a GL cube face is its top (t = 0 at +Y for the side faces).
    guarded(cmd, kExitIO, [&] { tex::write_exr(a.out, N, N, layers, false); });
    return;
  }
  // Horizontal cross, 4N x 3N: row 1 is −X +Z +X −Z, +Y above +Z, −Y below it; empty cells 0.
  const int W = 4 * N, H = 3 * N;
  std::vector<uint8_t> img(static_cast<size_t>(W) * H * bpt, 0);
  const int cell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};  // (column, row) per face
  for (int f = 0; f < 6; ++f) {
    const auto& src = cube.face(f).level(0).data;
    for (int y = 0; y < N; ++y)
      std::memcpy(img.data() + ((static_cast<size_t>(cell[f][1]) * N + y) * W + static_cast<size_t>(cell[f][0]) * N) * bpt,
                  src.data() + static_cast<size_t>(y) * N * bpt, static_cast<size_t>(N) * bpt);
  }
  write_level(cmd, a.out, format, W, H, img, false);
}

// ---- sample -----------------------------------------------------------------------------------

struct SampleArgs {
  int cube = 0;
  std::string brick, image, format = "rgb8", encoding = "toolkit", filter, wrap, precision = "exact",
                         normalize = "cubemap";
  bool seamless = false;
  float lod = 0.0f;
  std::vector<std::string> coords;
  bool cube_given = false, brick_given = false, image_given = false;
};

/// `text` for an error message: at most 40 characters, control characters as '?'.
std::string quoted_excerpt(std::string_view text) {
  constexpr size_t kMax = 40;
  std::string out;
  for (char ch : text.substr(0, kMax)) out += std::iscntrl(static_cast<unsigned char>(ch)) ? '?' : ch;
  if (text.size() > kMax) out += "...";
  return out;
}

/// "a,b" or "a,b,c" into v[0 .. want); false unless exactly `want` finite numbers.
bool parse_numbers(std::string_view line, int want, float* v) {
  int n = 0;
  size_t pos = 0;
  while (true) {
    const size_t comma = std::min(line.find(',', pos), line.size());
    std::string_view item = line.substr(pos, comma - pos);
    const auto b = item.find_first_not_of(" \t\r"), e = item.find_last_not_of(" \t\r");
    if (b == std::string_view::npos || n >= want) return false;
    const std::string number(item.substr(b, e - b + 1));
    char* end = nullptr;
    v[n] = std::strtof(number.c_str(), &end);
    if (end != number.c_str() + number.size() || !std::isfinite(v[n])) return false;
    ++n;
    if (comma == line.size()) break;
    pos = comma + 1;
  }
  return n == want;
}

[[noreturn]] void bad_coord(int components, const std::string& where, std::string_view text) {
  throw CommandError(kExitInput, "sample", where + ": expected " + (components == 3 ? "x,y,z" : "s,t") +
                                               " (finite numbers), got '" + quoted_excerpt(text) + "'");
}

enum class LineRead { Ok, End, TooLong };
/// One line (without its '\n') of at most `max` characters.
LineRead read_line(std::streambuf& sb, std::string& line, size_t max) {
  line.clear();
  int c = sb.sbumpc();
  if (c == std::char_traits<char>::eof()) return LineRead::End;
  for (; c != std::char_traits<char>::eof() && c != '\n'; c = sb.sbumpc()) {
    if (line.size() == max) return LineRead::TooLong;
    line.push_back(static_cast<char>(c));
  }
  return LineRead::Ok;
}

void run_sample(SampleArgs a, std::istream& in, std::ostream& out) {
  const std::string cmd = "sample";
  const int sources = int(a.cube_given) + int(a.brick_given) + int(a.image_given);
  if (sources != 1) throw CommandError(kExitUsage, cmd, "give exactly one of --cube SIZE, --brick [SIZE], --image FILE");
  // "--brick 0.5,0.5": CLI11 hands the coordinate to --brick; take it back.
  if (a.brick_given && a.brick.find(',') != std::string::npos) {
    a.coords.insert(a.coords.begin(), a.brick);
    a.brick.clear();
  }
  const bool is_cube = a.cube_given;
  tex::SamplerState st;
  st.precision = parse_or_usage<tex::Precision>(cmd, "--precision", a.precision);
  st.seamless = a.seamless;
  const std::string filter = a.filter.empty() ? (is_cube ? "linear" : "linear_mipmap_linear") : a.filter;
  st.min_filter = parse_or_usage<tex::Filter>(cmd, "--filter", filter);
  st.mag_filter = (st.min_filter == tex::Filter::Nearest || st.min_filter == tex::Filter::NearestMipmapNearest ||
                   st.min_filter == tex::Filter::NearestMipmapLinear)
                      ? tex::Filter::Nearest
                      : tex::Filter::Linear;
  st.wrap_s = st.wrap_t = parse_or_usage<tex::Wrap>(cmd, "--wrap", a.wrap.empty() ? (is_cube ? "clamp_to_edge" : "repeat") : a.wrap);
  const auto method = parse_or_usage<tex::NormalizeMethod>(cmd, "--normalize", a.normalize);
  if (!is_cube && method != tex::NormalizeMethod::CubeMap)
    throw CommandError(kExitUsage, cmd, "--normalize applies to --cube only");

  tex::TextureCube cube;
  tex::Texture2D t2;
  if (is_cube) {
    const auto format = parse_or_usage<tex::Format>(cmd, "--format", a.format);
    const auto enc = parse_or_usage<tex::CubeEncoding>(cmd, "--encoding", a.encoding);
    cube = guarded(cmd, kExitUsage, [&] { return tex::make_normalization_cube(a.cube, format, enc); });
  } else if (a.brick_given) {
    int size = 128;
    if (!a.brick.empty()) {
      try {
        size_t used = 0;
        size = std::stoi(a.brick, &used);
        if (used != a.brick.size()) throw std::invalid_argument(a.brick);
      } catch (const std::exception&) {
        throw CommandError(kExitUsage, cmd, "bad --brick size '" + a.brick + "'");
      }
    }
    t2 = guarded(cmd, kExitUsage, [&] { return tex::make_normal_map(tex::brick_height_field(size), {}); });
  } else {
    const tex::ImageData img = guarded(cmd, kExitInput, [&] { return tex::read_image(a.image, tex::kTextureReadLimits); });
    // Values that are all exact k / 255 (8-bit files) become a UNORM8 texture, others float.
    const int nc = img.channels;
    bool unorm8 = true;
    for (float v : img.pixels)
      if (!(v >= 0.0f && v <= 1.0f) || static_cast<float>(std::lround(v * 255.0f)) / 255.0f != v) {
        unorm8 = false;
        break;
      }
    tex::Format f;
    if (nc == 1) f = unorm8 ? tex::Format::R8 : tex::Format::R32F;
    else if (nc == 2) f = unorm8 ? tex::Format::RG8 : tex::Format::RGBA32F;
    else if (nc == 3) f = unorm8 ? tex::Format::RGB8 : tex::Format::RGB32F;
    else f = unorm8 ? tex::Format::RGBA8 : tex::Format::RGBA32F;
    const int fc = tex::channels(f), use = std::min(nc, 4);
    std::vector<float> v(static_cast<size_t>(img.width) * img.height * fc, 0.0f);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        for (int c = 0; c < fc; ++c) {
          float val = c < use ? img.at(x, img.height - 1 - y, c) : (c == 3 ? 1.0f : 0.0f);
          v[(static_cast<size_t>(y) * img.width + x) * fc + c] = val;
        }
    t2 = guarded(cmd, kExitInput, [&] { return tex::Texture2D::from_floats(f, img.width, img.height, v); });
    t2.generate_mipmaps();
  }

  const int want = is_cube ? 3 : 2;
  std::vector<SampleCoord> coords;
  if (!a.coords.empty()) {
    for (size_t i = 0; i < a.coords.size(); ++i)
      coords.push_back(parse_sample_coord(a.coords[i], want, "argument " + std::to_string(i + 1)));
  } else {
    coords = read_sample_csv(in, want);
  }
  if (!std::isfinite(a.lod)) throw CommandError(kExitUsage, cmd, "--lod must be a finite number");

  out << (is_cube ? "x,y,z,r,g,b,a\n" : "s,t,r,g,b,a\n");
  char buf[256];
  for (const SampleCoord& coord : coords) {
    const float* c = coord.data();
    float r[4];
    if (is_cube) {
      tex::SamplerCube s{.texture = &cube, .state = st, .method = method};
      tex::sampleCube(s, c, c + 1, c + 2, 1, r, a.lod);
      std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", c[0], c[1], c[2], r[0], r[1], r[2], r[3]);
    } else {
      tex::Sampler2D s{.texture = &t2, .state = st};
      tex::sample2D(s, c, c + 1, 1, r, a.lod);
      std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", c[0], c[1], r[0], r[1], r[2], r[3]);
    }
    out << buf;
  }
  out.flush();
}

/// The callback body: CommandError (and any stray tex::Error, as an input error) to CLI::RuntimeError.
template <class F>
void as_callback(const char* cmd, F&& f) {
  try {
    f();
  } catch (const CommandError& e) {
    throw CLI::RuntimeError(e.what(), e.exit_code);
  } catch (const tex::Error& e) {
    throw CLI::RuntimeError(std::string(cmd) + ": " + e.what(), kExitInput);
  }
}

}  // namespace

SampleCoord parse_sample_coord(const std::string& text, int components, const std::string& where) {
  SampleCoord c{0, 0, 0};
  if (!parse_numbers(text, components, c.data())) bad_coord(components, where, text);
  return c;
}

std::vector<SampleCoord> read_sample_csv(std::istream& in, int components, const SampleCsvLimits& limits) {
  std::vector<SampleCoord> rows;
  std::streambuf* sb = in.rdbuf();
  if (sb == nullptr) return rows;
  std::string line;
  for (size_t n = 1;; ++n) {
    const LineRead got = read_line(*sb, line, limits.max_line_length);
    if (got == LineRead::End) break;
    const std::string where = "line " + std::to_string(n);
    if (got == LineRead::TooLong)
      throw CommandError(kExitInput, "sample", where + ": longer than " + std::to_string(limits.max_line_length) + " characters");
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    // An optional header: a first line that starts with a letter.
    if (n == 1 && std::isalpha(static_cast<unsigned char>(line[b]))) continue;
    if (rows.size() == limits.max_rows)
      throw CommandError(kExitInput, "sample", where + ": more than " + std::to_string(limits.max_rows) + " coordinates");
    rows.push_back(parse_sample_coord(line, components, where));
  }
  if (in.bad()) throw CommandError(kExitInput, "sample", "cannot read the coordinates on stdin");
  return rows;
}

void add_texture_commands(CLI::App& app) {
  {
    auto a = std::make_shared<NormalMapArgs>();
    auto* sub = app.add_subcommand("normalmap", "Make a normal map from a height image (spec §4)");
    sub->add_option("IN", a->in, "height image (PNG, EXR, TIFF …; top row first)")->required();
    sub->add_option("OUT", a->out, "normal map: .png (8/16-bit) or .exr (float)")->required();
    sub->add_option("--kernel", a->kernel, "forward|central|sobel|scharr (default forward, the book's)");
    sub->add_option("--scale", a->scale, "bump scale multiplying height differences (default 1)");
    sub->add_option("--wrap", a->wrap, "borders: wrap|clamp (default wrap)");
    sub->add_option("--green", a->green, "up (OpenGL) | down (DirectX) (default up)");
    sub->add_option("--channel", a->channel, "height channel: N|r|g|b|a|luminance");
    sub->add_option("--format", a->format, "rgb8|rgb16|rgb32f (default rgb8)");
    sub->callback([a] { as_callback("normalmap", [&] { run_normalmap(*a); }); });
  }
  {
    auto a = std::make_shared<CubeMapArgs>();
    auto* sub = app.add_subcommand("cubemap", "Write a normalization cube map (spec §3)");
    sub->add_option("OUT", a->out, "output .png or .exr")->required();
    sub->add_option("--size", a->size, "face size 1…4096 (default 32)");
    sub->add_option("--format", a->format, "rgb8|rgb16|rgb32f (default rgb8)");
    sub->add_option("--encoding", a->encoding, "toolkit|nearest (default toolkit; toolkit is rgb8 only)");
    sub->add_option("--layout", a->layout, "cross (horizontal cross image) | layers (EXR layers px,nx,py,ny,pz,nz)");
    sub->callback([a] { as_callback("cubemap", [&] { run_cubemap(*a); }); });
  }
  {
    auto a = std::make_shared<SampleArgs>();
    auto* sub = app.add_subcommand("sample", "Evaluate a texture unit at coordinates; prints CSV");
    auto* cube = sub->add_option("--cube", a->cube, "normalization cube map of this face size");
    auto* brick = sub->add_option("--brick", a->brick, "the brick normal map (default size 128)")->expected(0, 1);
    auto* image = sub->add_option("--image", a->image, "an image file as a 2D texture (with box mipmaps)");
    sub->add_option("--format", a->format, "cube format rgb8|rgb16|rgb32f");
    sub->add_option("--encoding", a->encoding, "cube encoding toolkit|nearest");
    sub->add_option("--filter", a->filter, "min filter (GL name); default linear_mipmap_linear (2D), linear (cube)");
    sub->add_option("--wrap", a->wrap, "repeat|clamp_to_edge|mirrored_repeat");
    sub->add_option("--precision", a->precision, "exact|hardware");
    sub->add_flag("--seamless", a->seamless, "cube maps: filter across faces");
    sub->add_option("--lod", a->lod, "explicit level of detail (default 0)");
    sub->add_option("--normalize", a->normalize, "cube: cubemap|math|reference|none");
    sub->add_option("COORDS", a->coords, "\"s,t\" or \"x,y,z\"; none: CSV lines on stdin");
    sub->callback([a, cube, brick, image] {
      SampleArgs args = *a;
      args.cube_given = cube->count() > 0;
      args.brick_given = brick->count() > 0;
      args.image_given = image->count() > 0;
      as_callback("sample", [&] { run_sample(std::move(args), std::cin, std::cout); });
    });
  }
}

}  // namespace cgprog
