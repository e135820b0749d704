// JSON scene files <-> Scene (see scene_json.h; the format is documented in programs/CLI.md).
//
// Positions of keys: nlohmann::json keeps no source positions for keys or values, so after
// nlohmann has accepted the text, PositionIndex scans it once more with a small tokenizer that
// follows the same grammar (strings with escapes, comments) and records the byte offset of every
// key and array element under its path ("/camera/eye/1"). Error messages turn that offset into a
// line. The same scan rejects duplicate keys, which nlohmann would silently collapse.
#include "programs/scene_json.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>

namespace cgprog {

using nlohmann::json;
namespace fs = std::filesystem;

// ---- enum names ------------------------------------------------------------------------------

namespace names {

std::string_view to_string(cgp::CullFace c) {
  switch (c) {
    case cgp::CullFace::None: return "none";
    case cgp::CullFace::Back: return "back";
    case cgp::CullFace::Front: return "front";
    case cgp::CullFace::FrontAndBack: return "front_and_back";
  }
  return "?";
}
std::string_view to_string(cgp::LaneMode m) {
  switch (m) {
    case cgp::LaneMode::Scalar: return "scalar";
    case cgp::LaneMode::Simd: return "simd";
  }
  return "?";
}
template <class E>
static bool parse_from(std::string_view s, E& out, const std::vector<E>& all) {
  for (E v : all) {
    if (cgprog::names::to_string(v) == s) {
      out = v;
      return true;
    }
  }
  return false;
}
bool parse(std::string_view s, cgp::CullFace& c) { return parse_from(s, c, all_cull_faces()); }
bool parse(std::string_view s, cgp::LaneMode& m) { return parse_from(s, m, all_lane_modes()); }

const std::vector<tex::Filter>& all_filters() {
  static const std::vector<tex::Filter> v{tex::Filter::Nearest, tex::Filter::Linear,
                                          tex::Filter::NearestMipmapNearest, tex::Filter::LinearMipmapNearest,
                                          tex::Filter::NearestMipmapLinear, tex::Filter::LinearMipmapLinear};
  return v;
}
const std::vector<tex::Wrap>& all_wraps() {
  static const std::vector<tex::Wrap> v{tex::Wrap::Repeat, tex::Wrap::ClampToEdge, tex::Wrap::MirroredRepeat};
  return v;
}
const std::vector<tex::Precision>& all_precisions() {
  static const std::vector<tex::Precision> v{tex::Precision::Exact, tex::Precision::Hardware};
  return v;
}
const std::vector<tex::NormalizeMethod>& all_normalize_methods() {
  static const std::vector<tex::NormalizeMethod> v{tex::NormalizeMethod::CubeMap, tex::NormalizeMethod::Math,
                                                   tex::NormalizeMethod::Reference, tex::NormalizeMethod::None};
  return v;
}
const std::vector<tex::Format>& all_formats() {
  static const std::vector<tex::Format> v{tex::Format::R8,     tex::Format::RG8,    tex::Format::RGB8,
                                          tex::Format::RGBA8,  tex::Format::RGB16,  tex::Format::RGBA16,
                                          tex::Format::R32F,   tex::Format::RGB32F, tex::Format::RGBA32F};
  return v;
}
const std::vector<tex::Kernel>& all_kernels() {
  static const std::vector<tex::Kernel> v{tex::Kernel::Forward, tex::Kernel::Central, tex::Kernel::Sobel,
                                          tex::Kernel::Scharr};
  return v;
}
const std::vector<tex::Border>& all_borders() {
  static const std::vector<tex::Border> v{tex::Border::Wrap, tex::Border::Clamp};
  return v;
}
const std::vector<tex::Green>& all_greens() {
  static const std::vector<tex::Green> v{tex::Green::Up, tex::Green::Down};
  return v;
}
const std::vector<tex::CubeEncoding>& all_cube_encodings() {
  static const std::vector<tex::CubeEncoding> v{tex::CubeEncoding::Toolkit, tex::CubeEncoding::Nearest};
  return v;
}
const std::vector<tex::MathNormalize>& all_math_normalizers() {
  static const std::vector<tex::MathNormalize> v{
      tex::MathNormalize::Float,       tex::MathNormalize::Reference, tex::MathNormalize::RsqrtEstimate,
      tex::MathNormalize::RsqrtNewton, tex::MathNormalize::BitTrick,  tex::MathNormalize::Half,
      tex::MathNormalize::Fixed,       tex::MathNormalize::None};
  return v;
}
const std::vector<cgp::CullFace>& all_cull_faces() {
  static const std::vector<cgp::CullFace> v{cgp::CullFace::None, cgp::CullFace::Back, cgp::CullFace::Front,
                                            cgp::CullFace::FrontAndBack};
  return v;
}
const std::vector<cgp::LaneMode>& all_lane_modes() {
  static const std::vector<cgp::LaneMode> v{cgp::LaneMode::Simd, cgp::LaneMode::Scalar};
  return v;
}

}  // namespace names

namespace {

template <class E>
std::string name_of(E v) {
  if constexpr (std::is_same_v<E, cgp::CullFace> || std::is_same_v<E, cgp::LaneMode>) {
    return std::string(cgprog::names::to_string(v));
  } else {
    return std::string(to_string(v));
  }
}

/// Names compare case-insensitively with '-' and '_' equal, so "clamp-to-edge" finds clamp_to_edge.
bool same_name(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    auto norm = [](char c) { return c == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
    if (norm(a[i]) != norm(b[i])) return false;
  }
  return true;
}

}  // namespace

// ---- text positions ----------------------------------------------------------------------------

TextPosition text_position(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  TextPosition p;
  size_t line_start = 0;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      line_start = i + 1;
    }
  }
  p.column = static_cast<int>(offset - line_start) + 1;
  return p;
}

namespace {

/// Byte offsets of keys and array elements by path, from a text nlohmann has already accepted.
class PositionIndex {
 public:
  PositionIndex(std::string_view text, const std::string& file) : text_(text), file_(file) {
    skip_ws();
    value("");
  }
  /// Line of the key (or array element) at `path`; 0 when unknown.
  int line(const std::string& path) const {
    auto it = offsets_.find(path);
    return it == offsets_.end() ? 0 : text_position(text_, it->second).line;
  }

 private:
  std::string_view text_;
  const std::string& file_;
  size_t i_ = 0;
  std::unordered_map<std::string, size_t> offsets_;

  bool at_end() const { return i_ >= text_.size(); }
  void skip_ws() {
    while (!at_end()) {
      char c = text_[i_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        ++i_;
      } else if (c == '/' && i_ + 1 < text_.size() && text_[i_ + 1] == '/') {
        // As nlohmann's lexer: a line comment ends at LF or CR.
        while (!at_end() && text_[i_] != '\n' && text_[i_] != '\r') ++i_;
      } else if (c == '/' && i_ + 1 < text_.size() && text_[i_ + 1] == '*') {
        size_t end = text_.find("*/", i_ + 2);
        i_ = end == std::string_view::npos ? text_.size() : end + 2;
      } else if (i_ == 0 && text_.substr(0, 3) == "\xEF\xBB\xBF") {
        i_ = 3;  // UTF-8 byte order mark
      } else {
        return;
      }
    }
  }
  static void append_utf8(std::string& out, uint32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  uint32_t hex4() {
    uint32_t v = 0;
    for (int k = 0; k < 4 && !at_end(); ++k, ++i_) {
      char c = text_[i_];
      v = v * 16 + static_cast<uint32_t>(std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                                                                                     : (std::tolower(c) - 'a' + 10));
    }
    return v;
  }
  /// A string token at i_ (the opening quote), decoded as nlohmann decodes it.
  std::string string_token() {
    std::string out;
    ++i_;
    while (!at_end() && text_[i_] != '"') {
      char c = text_[i_++];
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_end()) break;
      char e = text_[i_++];
      switch (e) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'u': {
          uint32_t cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && i_ + 1 < text_.size() && text_[i_] == '\\' && text_[i_ + 1] == 'u') {
            i_ += 2;
            uint32_t lo = hex4();
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          append_utf8(out, cp);
          break;
        }
        default: out += e; break;  // \" \\ \/
      }
    }
    ++i_;  // closing quote
    return out;
  }
  void value(const std::string& path) {
    if (at_end()) return;
    char c = text_[i_];
    if (c == '{') {
      ++i_;
      std::set<std::string> seen;
      skip_ws();
      while (!at_end() && text_[i_] != '}') {
        const size_t key_offset = i_;
        if (text_[i_] != '"') return;  // not reached for text nlohmann accepted
        std::string key = string_token();
        std::string child = path + "/" + key;
        if (!seen.insert(key).second) {
          throw SceneError(file_ + ":" + std::to_string(text_position(text_, key_offset).line) +
                           ": duplicate key '" + key + "'");
        }
        offsets_[child] = key_offset;
        skip_ws();
        if (!at_end() && text_[i_] == ':') ++i_;
        skip_ws();
        value(child);
        skip_ws();
        if (!at_end() && text_[i_] == ',') ++i_;
        skip_ws();
        if (i_ == key_offset) return;  // no progress: not JSON nlohmann accepted; stop, never loop
      }
      ++i_;
    } else if (c == '[') {
      ++i_;
      skip_ws();
      for (int n = 0; !at_end() && text_[i_] != ']'; ++n) {
        const size_t element_offset = i_;
        std::string child = path + "/" + std::to_string(n);
        offsets_[child] = element_offset;
        value(child);
        skip_ws();
        if (!at_end() && text_[i_] == ',') ++i_;
        skip_ws();
        if (i_ == element_offset) return;  // no progress (see above)
      }
      ++i_;
    } else if (c == '"') {
      string_token();
    } else {
      while (!at_end() && std::string_view(",]} \t\r\n/").find(text_[i_]) == std::string_view::npos) ++i_;
    }
  }
};

// ---- reading -----------------------------------------------------------------------------------

/// Reads one scene file's parsed JSON into a Scene, with positioned one-line errors.
class Reader {
 public:
  Reader(std::string_view text, const std::string& file, const fs::path* resolve_dir)
      : file_(file), index_(text, file), resolve_dir_(resolve_dir) {}

  Scene scene(const json& root) {
    if (!root.is_object()) fail("", "a scene file must hold a JSON object, got " + std::string(root.type_name()));
    check_keys(root, "", "scene",
               {"base", "name", "description", "vertexProgram", "fragmentProgram", "width", "height",
                "clearColor", "depthTest", "cull", "camera", "geometry", "lightPosition", "lightAngle",
                "eyePosition", "ambient", "LMd", "LMs", "normalMap", "decal", "normalizeCube", "animation",
                "drawLightMarker"});
    Scene s;
    if (auto it = root.find("base"); it != root.end()) {
      std::string base = string_value(*it, "/base", "base");
      auto names = builtin_scene_names();
      if (std::find(names.begin(), names.end(), base) == names.end()) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        fail("/base", "unknown base scene '" + base + "'; built-in scenes: " + list);
      }
      s = builtin_scene(base);
    } else {
      s.name = fs::path(file_).stem().string();
    }
    get(root, "", "name", s.name);
    get(root, "", "description", s.description);
    get(root, "", "vertexProgram", s.vertex_program);
    get(root, "", "fragmentProgram", s.fragment_program);
    get(root, "", "width", s.width);
    get(root, "", "height", s.height);
    get(root, "", "clearColor", s.clear_color);
    get(root, "", "depthTest", s.depth_test);
    get(root, "", "cull", s.cull, names::all_cull_faces());
    if (const json* c = object(root, "", "camera")) camera(*c, "/camera", s.camera);
    if (const json* g = object(root, "", "geometry")) geometry(*g, "/geometry", s.geometry);
    get(root, "", "lightPosition", s.light_position);
    get(root, "", "lightAngle", s.light_angle);
    get(root, "", "eyePosition", s.eye_position);
    get(root, "", "ambient", s.ambient);
    get(root, "", "LMd", s.LMd);
    get(root, "", "LMs", s.LMs);
    if (const json* t = object(root, "", "normalMap")) texture(*t, "/normalMap", s.normal_map);
    if (auto it = root.find("decal"); it != root.end()) {
      if (it->is_null()) {
        s.decal.reset();
      } else {
        const json* t = object(root, "", "decal");
        Texture2DSpec d = s.decal.value_or(Texture2DSpec{});
        texture(*t, "/decal", d);
        s.decal = d;
      }
    }
    if (const json* c = object(root, "", "normalizeCube")) cube(*c, "/normalizeCube", s.normalize_cube);
    if (const json* a = object(root, "", "animation")) animation(*a, "/animation", s.animation);
    get(root, "", "drawLightMarker", s.draw_light_marker);
    return s;
  }

 private:
  const std::string& file_;
  PositionIndex index_;
  const fs::path* resolve_dir_;

  /// "camera.eye[1]" from "/camera/eye/1".
  static std::string display(const std::string& path) {
    std::string out;
    size_t i = 1;
    while (i <= path.size()) {
      size_t j = path.find('/', i);
      if (j == std::string::npos) j = path.size();
      std::string part = path.substr(i, j - i);
      bool index = !part.empty() && std::all_of(part.begin(), part.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
      if (index && !out.empty()) {
        out += "[" + part + "]";
      } else {
        out += (out.empty() ? "" : ".") + part;
      }
      i = j + 1;
    }
    return out;
  }
  static std::string quoted(const std::string& path) {
    std::string q = "'";
    q += display(path);
    q += "'";
    return q;
  }
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    int line = index_.line(path);
    throw SceneError(file_ + (line > 0 ? std::string(":") + std::to_string(line) : std::string()) + ": " + message);
  }
  [[noreturn]] void type_error(const json& v, const std::string& path, const char* expected) const {
    fail(path, quoted(path) + " must be " + expected + ", got " + v.type_name() +
                   (v.is_primitive() && !v.is_null() ? " " + v.dump() : std::string()));
  }
  void check_keys(const json& obj, const std::string& path, const std::string& context,
                  std::initializer_list<std::string_view> valid) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (std::find(valid.begin(), valid.end(), it.key()) != valid.end()) continue;
      std::string list;
      for (auto k : valid) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(path + "/" + it.key(), "unknown key '" + it.key() + "' in '" + context + "'; valid keys: " + list);
    }
  }
  const json* object(const json& parent, const std::string& path, const char* key) const {
    auto it = parent.find(key);
    if (it == parent.end()) return nullptr;
    if (!it->is_object()) type_error(*it, path + "/" + key, "an object");
    return &*it;
  }

  // Values
  std::string string_value(const json& v, const std::string& path, const char*) const {
    if (!v.is_string()) type_error(v, path, "a string");
    return v.get<std::string>();
  }
  bool bool_value(const json& v, const std::string& path) const {
    if (!v.is_boolean()) type_error(v, path, "true or false");
    return v.get<bool>();
  }
  int int_value(const json& v, const std::string& path) const {
    constexpr double lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
    if (v.is_number_unsigned()) {
      if (v.get<uint64_t>() > static_cast<uint64_t>(hi)) fail(path, quoted(path) + " is out of range: " + v.dump());
      return static_cast<int>(v.get<uint64_t>());
    }
    if (v.is_number_integer()) {
      int64_t x = v.get<int64_t>();
      if (x < lo || x > hi) fail(path, quoted(path) + " is out of range: " + v.dump());
      return static_cast<int>(x);
    }
    if (v.is_number_float()) {
      double d = v.get<double>();
      if (!std::isfinite(d)) fail(path, quoted(path) + " is not a finite number (a literal like 1e999 overflows to infinity)");
      if (d != std::floor(d)) type_error(v, path, "an integer");
      if (d < lo || d > hi) fail(path, quoted(path) + " is out of range: " + v.dump());
      return static_cast<int>(d);
    }
    type_error(v, path, "an integer");
  }
  float float_value(const json& v, const std::string& path) const {
    if (!v.is_number()) type_error(v, path, "a number");
    double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, quoted(path) + " is not a finite number (a literal like 1e999 overflows to infinity)");
    if (std::fabs(d) > std::numeric_limits<float>::max())
      fail(path, quoted(path) + " is too large for a float (magnitude above 3.4e38): " + v.dump());
    return static_cast<float>(d);
  }
  template <size_t N>
  std::array<float, N> vec_value(const json& v, const std::string& path) const {
    static const std::string expected = std::string("an array of ") + std::to_string(N) + " numbers";
    if (!v.is_array() || v.size() != N) {
      if (v.is_array()) fail(path, quoted(path) + " must be " + expected + ", got " + std::to_string(v.size()) + " elements");
      type_error(v, path, expected.c_str());
    }
    std::array<float, N> out{};
    for (size_t k = 0; k < N; ++k) out[k] = float_value(v[k], path + "/" + std::to_string(k));
    return out;
  }
  template <class E>
  E enum_value(const json& v, const std::string& path, const std::vector<E>& all) const {
    if (!v.is_string()) type_error(v, path, "a string");
    const std::string s = v.get<std::string>();
    for (E e : all) {
      if (same_name(name_of(e), s)) return e;
    }
    fail(path, "unknown value '" + s + "' for '" + display(path) + "'; valid values: " + names::list(all));
  }
  std::string path_value(const json& v, const std::string& path) const {
    std::string p = string_value(v, path, nullptr);
    if (resolve_dir_ && !p.empty() && fs::path(p).is_relative()) {
      p = (*resolve_dir_ / p).lexically_normal().string();
    }
    return p;
  }

  // Optional keys: assign when present.
  void get(const json& o, const std::string& path, const char* key, std::string& out) const {
    if (auto it = o.find(key); it != o.end()) out = string_value(*it, path + "/" + key, key);
  }
  void get(const json& o, const std::string& path, const char* key, bool& out) const {
    if (auto it = o.find(key); it != o.end()) out = bool_value(*it, path + "/" + key);
  }
  void get(const json& o, const std::string& path, const char* key, int& out) const {
    if (auto it = o.find(key); it != o.end()) out = int_value(*it, path + "/" + key);
  }
  void get(const json& o, const std::string& path, const char* key, float& out) const {
    if (auto it = o.find(key); it != o.end()) out = float_value(*it, path + "/" + key);
  }
  template <size_t N>
  void get(const json& o, const std::string& path, const char* key, std::array<float, N>& out) const {
    if (auto it = o.find(key); it != o.end()) out = vec_value<N>(*it, path + "/" + key);
  }
  template <class E>
  void get(const json& o, const std::string& path, const char* key, E& out, const std::vector<E>& all) const {
    if (auto it = o.find(key); it != o.end()) out = enum_value(*it, path + "/" + key, all);
  }
  void get_path(const json& o, const std::string& path, const char* key, std::string& out) const {
    if (auto it = o.find(key); it != o.end()) out = path_value(*it, path + "/" + key);
  }

  // Objects
  void camera(const json& o, const std::string& p, Camera& c) const {
    check_keys(o, p, "camera", {"eye", "center", "up", "fovy", "aspect", "zNear", "zFar"});
    get(o, p, "eye", c.eye);
    get(o, p, "center", c.center);
    get(o, p, "up", c.up);
    get(o, p, "fovy", c.fovy_degrees);
    get(o, p, "aspect", c.aspect);
    get(o, p, "zNear", c.z_near);
    get(o, p, "zFar", c.z_far);
  }
  void geometry(const json& o, const std::string& p, Geometry& g) const {
    check_keys(o, p, "geometry", {"shape", "obj", "rings", "sides", "ringRadius", "tubeRadius"});
    get(o, p, "shape", g.shape);
    get_path(o, p, "obj", g.obj_path);
    get(o, p, "rings", g.rings);
    get(o, p, "sides", g.sides);
    get(o, p, "ringRadius", g.ring_radius);
    get(o, p, "tubeRadius", g.tube_radius);
  }
  void sampler(const json& o, const std::string& p, const std::string& context, tex::SamplerState& s) const {
    check_keys(o, p, context,
               {"minFilter", "magFilter", "wrapS", "wrapT", "precision", "seamless", "srgb", "lodBias"});
    get(o, p, "minFilter", s.min_filter, names::all_filters());
    get(o, p, "magFilter", s.mag_filter, names::all_filters());
    get(o, p, "wrapS", s.wrap_s, names::all_wraps());
    get(o, p, "wrapT", s.wrap_t, names::all_wraps());
    get(o, p, "precision", s.precision, names::all_precisions());
    get(o, p, "seamless", s.seamless);
    get(o, p, "srgb", s.srgb);
    get(o, p, "lodBias", s.lod_bias);
  }
  void texture(const json& o, const std::string& p, Texture2DSpec& t) const {
    const std::string context = display(p);
    check_keys(o, p, context,
               {"source", "path", "size", "kernel", "scale", "border", "green", "channel", "format", "mipmaps",
                "sampler"});
    get(o, p, "source", t.source);
    get_path(o, p, "path", t.path);
    get(o, p, "size", t.size);
    get(o, p, "kernel", t.normal_map.kernel, names::all_kernels());
    get(o, p, "scale", t.normal_map.scale);
    get(o, p, "border", t.normal_map.border, names::all_borders());
    get(o, p, "green", t.normal_map.green, names::all_greens());
    get(o, p, "channel", t.channel);
    get(o, p, "format", t.format, names::all_formats());
    get(o, p, "mipmaps", t.mipmaps);
    if (const json* s = object(o, p, "sampler")) sampler(*s, p + "/sampler", context + ".sampler", t.sampler);
  }
  void cube(const json& o, const std::string& p, CubeSpec& c) const {
    check_keys(o, p, "normalizeCube",
               {"size", "format", "encoding", "mipmaps", "method", "math", "renormalize", "sampler"});
    get(o, p, "size", c.size);
    get(o, p, "format", c.format, names::all_formats());
    get(o, p, "encoding", c.encoding, names::all_cube_encodings());
    get(o, p, "mipmaps", c.mipmaps);
    get(o, p, "method", c.method, names::all_normalize_methods());
    if (auto it = o.find("math"); it != o.end())
      c.math = static_cast<uint8_t>(enum_value(*it, p + "/math", names::all_math_normalizers()));
    get(o, p, "renormalize", c.renormalize);
    if (const json* s = object(o, p, "sampler")) sampler(*s, p + "/sampler", "normalizeCube.sampler", c.sampler);
  }
  void animation(const json& o, const std::string& p, Animation& a) const {
    check_keys(o, p, "animation", {"kind", "frame"});
    get(o, p, "kind", a.kind);
    get(o, p, "frame", a.frame);
  }
};

// ---- writing -----------------------------------------------------------------------------------

/// The float as its shortest decimal that reads back to the same float (0.1f -> 0.1, not
/// 0.100000001490116). NaN and infinities (only possible in scenes built in code) print as null.
json jf(float f) {
  if (!std::isfinite(f)) return nullptr;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, f);
  return std::strtod(std::string(buf, r.ptr).c_str(), nullptr);
}
template <size_t N>
json jv(const std::array<float, N>& v) {
  json a = json::array();
  for (float f : v) a.push_back(jf(f));
  return a;
}
json sampler_json(const tex::SamplerState& s) {
  return json{{"minFilter", name_of(s.min_filter)}, {"magFilter", name_of(s.mag_filter)},
              {"wrapS", name_of(s.wrap_s)},         {"wrapT", name_of(s.wrap_t)},
              {"precision", name_of(s.precision)},  {"seamless", s.seamless},
              {"srgb", s.srgb},                     {"lodBias", jf(s.lod_bias)}};
}
json texture_json(const Texture2DSpec& t) {
  return json{{"source", t.source},
              {"path", t.path},
              {"size", t.size},
              {"kernel", name_of(t.normal_map.kernel)},
              {"scale", jf(t.normal_map.scale)},
              {"border", name_of(t.normal_map.border)},
              {"green", name_of(t.normal_map.green)},
              {"channel", t.channel},
              {"format", name_of(t.format)},
              {"mipmaps", t.mipmaps},
              {"sampler", sampler_json(t.sampler)}};
}

}  // namespace

json to_json(const Scene& s) {
  // nlohmann::json keeps object keys sorted; the documented order is in CLI.md.
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["vertexProgram"] = s.vertex_program;
  j["fragmentProgram"] = s.fragment_program;
  j["width"] = s.width;
  j["height"] = s.height;
  j["clearColor"] = jv(s.clear_color);
  j["depthTest"] = s.depth_test;
  j["cull"] = name_of(s.cull);
  j["camera"] = json{{"eye", jv(s.camera.eye)},         {"center", jv(s.camera.center)},
                     {"up", jv(s.camera.up)},           {"fovy", jf(s.camera.fovy_degrees)},
                     {"aspect", jf(s.camera.aspect)},   {"zNear", jf(s.camera.z_near)},
                     {"zFar", jf(s.camera.z_far)}};
  j["geometry"] = json{{"shape", s.geometry.shape},
                       {"obj", s.geometry.obj_path},
                       {"rings", s.geometry.rings},
                       {"sides", s.geometry.sides},
                       {"ringRadius", jf(s.geometry.ring_radius)},
                       {"tubeRadius", jf(s.geometry.tube_radius)}};
  j["lightPosition"] = jv(s.light_position);
  j["lightAngle"] = jf(s.light_angle);
  j["eyePosition"] = jv(s.eye_position);
  j["ambient"] = jf(s.ambient);
  j["LMd"] = jv(s.LMd);
  j["LMs"] = jv(s.LMs);
  j["normalMap"] = texture_json(s.normal_map);
  j["decal"] = s.decal ? texture_json(*s.decal) : json(nullptr);
  const CubeSpec& c = s.normalize_cube;
  j["normalizeCube"] = json{{"size", c.size},
                            {"format", name_of(c.format)},
                            {"encoding", name_of(c.encoding)},
                            {"mipmaps", c.mipmaps},
                            {"method", name_of(c.method)},
                            {"math", name_of(static_cast<tex::MathNormalize>(c.math))},
                            {"renormalize", c.renormalize},
                            {"sampler", sampler_json(c.sampler)}};
  j["animation"] = json{{"kind", s.animation.kind}, {"frame", s.animation.frame}};
  j["drawLightMarker"] = s.draw_light_marker;
  return j;
}

namespace {

Scene parse_scene(std::string_view text, const std::string& filename, const fs::path* resolve_dir) {
  // JSON text cannot hold a NUL byte, and nlohmann's lexer would take one as the end of the input
  // (so a file cut by a NUL would be read as its first part). Refuse it by its position.
  if (auto nul = text.find('\0'); nul != std::string_view::npos) {
    TextPosition p = text_position(text, nul);
    throw SceneError(filename + ":" + std::to_string(p.line) + ":" + std::to_string(p.column) +
                     ": invalid JSON: a NUL byte (is this a binary file?)");
  }
  json root;
  try {
    root = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    // e.byte: 1-based index of the last character read, i.e. where the error was found.
    TextPosition p = text_position(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error …": keep the tail.
    if (auto k = what.find(": "); k != std::string::npos) what = what.substr(k + 2);
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw SceneError(filename + ":" + std::to_string(p.line) + ":" + std::to_string(p.column) +
                     ": invalid JSON: " + what);
  } catch (const json::out_of_range& e) {
    // "number overflow parsing '1e999'": nlohmann gives no position; find the literal's first use.
    std::string what = e.what();
    if (auto k = what.find("] "); k != std::string::npos) what = what.substr(k + 2);
    size_t offset = 0;
    if (auto q = what.find('\''); q != std::string::npos) {
      auto q2 = what.find('\'', q + 1);
      if (q2 != std::string::npos) {
        auto at = text.find(what.substr(q + 1, q2 - q - 1));
        if (at != std::string_view::npos) offset = at;
      }
    }
    TextPosition p = text_position(text, offset);
    throw SceneError(filename + ":" + std::to_string(p.line) + ":" + std::to_string(p.column) + ": " + what +
                     " (numbers must be finite and within float range)");
  }
  try {
    Reader reader(text, filename, resolve_dir);
    return reader.scene(root);
  } catch (const json::exception& e) {  // not expected: every access is type-checked first
    throw SceneError(filename + ": " + e.what());
  }
}

}  // namespace

Scene scene_from_json(std::string_view text, const std::string& filename) {
  return parse_scene(text, filename, nullptr);
}

Scene load_scene_file(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SceneError(name + ": cannot read scene file: no such file");
  if (fs::is_directory(path, ec)) throw SceneError(name + ": cannot read scene file: it is a folder");
  constexpr uintmax_t kMaxBytes = 64u << 20;
  if (auto size = fs::file_size(path, ec); !ec && size > kMaxBytes)
    throw SceneError(name + ": cannot read scene file: larger than 64 MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(name + ": cannot read scene file: permission denied or unreadable");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw SceneError(name + ": cannot read scene file: read error");
  const fs::path dir = fs::absolute(path, ec).parent_path();
  return parse_scene(buf.str(), name, &dir);
}

}  // namespace cgprog
