// The texture subcommands of the cgpipe command line: normalmap, cubemap, sample.
//
// Errors: the work runs in each subcommand's CLI11 callback; a failure throws
// CLI::RuntimeError(message, exit code), which programs/main.cpp catches around app.parse() and
// reports as the one line "cgpipe: error: <command>: <message>". Exit codes (as main.cpp's):
//   2  usage error: a bad option value or a missing/contradictory argument
//   3  input error: an unreadable image, a bad coordinate line
//   4  I/O error: an output file that cannot be written
#pragma once

#include <array>
#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "textures/texture.h"

namespace CLI {
class App;
}

namespace cgprog {

/// An error of a texture subcommand, inside cmd_textures.cpp: what() is "<command>: <message>".
/// The callbacks turn it into CLI::RuntimeError(what(), exit_code) for main.
struct CommandError : tex::Error {
  CommandError(int code, const std::string& command, const std::string& message)
      : tex::Error(command + ": " + message), exit_code(code) {}
  int exit_code;
};

inline constexpr int kExitUsage = 2;
inline constexpr int kExitInput = 3;
inline constexpr int kExitIO = 4;

/// One coordinate of `cgpipe sample`: s, t (2D; [2] is 0) or x, y, z (cube).
using SampleCoord = std::array<float, 3>;

struct SampleCsvLimits {
  size_t max_rows = 10'000'000;    ///< coordinates in one input (120 MB of rows)
  size_t max_line_length = 4096;   ///< characters of one line, its end of line excluded
};

/// The CSV input of `cgpipe sample`: one coordinate per line, `components` (2: "s,t", 3: "x,y,z")
/// finite numbers separated by commas (spaces around them allowed). Blank lines are skipped, and a
/// first line starting with a letter is a header. Throws
/// CommandError(kExitInput, "sample", "line N: expected x,y,z (finite numbers), got '…'") for a
/// bad line (the text quoted is cut at 40 characters, control characters shown as '?'), or
/// "line N: longer than … characters" / "line N: more than … coordinates" past the limits.
std::vector<SampleCoord> read_sample_csv(std::istream& in, int components, const SampleCsvLimits& limits = {});

/// One coordinate ("s,t" or "x,y,z") as given on the command line; `where` names it in the error
/// ("argument 2"). Throws CommandError(kExitInput, "sample", …) as read_sample_csv.
SampleCoord parse_sample_coord(const std::string& text, int components, const std::string& where);

/// Adds the subcommands `normalmap`, `cubemap` and `sample` to the cgpipe app.
void add_texture_commands(CLI::App& app);

}  // namespace cgprog
