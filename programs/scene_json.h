// JSON scene files <-> Scene. The format (every key, its type, default and meaning) is in
// programs/CLI.md, "Scene files". `cgpipe run X --print-scene` prints to_json(scene), which
// scene_from_json reads back to the identical Scene.
//
// Every error is a cgprog::SceneError with one line naming the file, the line (and column for JSON
// syntax errors) and the key: "scene.json:12: unknown key 'lightPositon' in 'scene'; valid keys: …".
//
// Enum-valued keys use the names the enums' to_string gives (pbrt style: the CLI flags, the scene
// files and the reports all spell them the same way); this header adds the names for the two
// pipeline enums the CLI and scene files need (cgp::CullFace, cgp::LaneMode). Call them qualified
// (cgprog::names::to_string) so they never compete with overloads pipeline/ may add later.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "programs/scene.h"
#include "textures/normalizers.h"

namespace cgprog {

/// Every field of the scene; enums by their to_string names, floats printed in their shortest
/// round-trip form (0.1f prints as 0.1), an absent decal as null.
nlohmann::json to_json(const Scene& scene);

/// Parse a scene file's text. `filename` names the input in error messages. Keys left out take the
/// values of the built-in scene named by the optional "base" key, or of Scene{} without one (the
/// name then defaults to the file name's stem). Paths are taken as written (see load_scene_file).
/// Does not call validate(): the CLI applies its flags first and validates the result.
Scene scene_from_json(std::string_view text, const std::string& filename);

/// Read and parse a scene file. Relative paths in it (geometry.obj, normalMap.path, decal.path) are
/// resolved against the file's folder and stored absolute, so a printed scene reads back the same
/// from anywhere. Throws SceneError naming the file when it cannot be read.
Scene load_scene_file(const std::filesystem::path& path);

/// Line and column (1-based) of byte offset `offset` in `text`.
struct TextPosition {
  int line = 1, column = 1;
};
TextPosition text_position(std::string_view text, size_t offset);

namespace names {
std::string_view to_string(cgp::CullFace);
std::string_view to_string(cgp::LaneMode);
bool parse(std::string_view, cgp::CullFace&);
bool parse(std::string_view, cgp::LaneMode&);

/// Every value of each enum used by scene files and flags, for parsing and error messages.
const std::vector<tex::Filter>& all_filters();
const std::vector<tex::Wrap>& all_wraps();
const std::vector<tex::Precision>& all_precisions();
const std::vector<tex::NormalizeMethod>& all_normalize_methods();
const std::vector<tex::Format>& all_formats();
const std::vector<tex::Kernel>& all_kernels();
const std::vector<tex::Border>& all_borders();
const std::vector<tex::Green>& all_greens();
const std::vector<tex::CubeEncoding>& all_cube_encodings();
const std::vector<tex::MathNormalize>& all_math_normalizers();
const std::vector<cgp::CullFace>& all_cull_faces();
const std::vector<cgp::LaneMode>& all_lane_modes();

/// "a, b, c": the to_string names of `values`.
template <class E>
std::string list(const std::vector<E>& values) {
  std::string out;
  for (const E& v : values) {
    if (!out.empty()) out += ", ";
    if constexpr (std::is_same_v<E, cgp::CullFace> || std::is_same_v<E, cgp::LaneMode>) {
      out += cgprog::names::to_string(v);
    } else {
      out += to_string(v);
    }
  }
  return out;
}
}  // namespace names

}  // namespace cgprog
