// The texture subcommands of the cgpipe command line: normalmap, cubemap, sample.
//
// Errors: the work runs in each subcommand's CLI11 callback; a failure throws
// CLI::RuntimeError(message, exit code), which programs/main.cpp catches around app.parse() and
// reports as the one line "cgpipe: error: <command>: <message>". Exit codes (as main.cpp's):
//   2  usage error: a bad option value or a missing/contradictory argument
//   3  input error: an unreadable image, a bad coordinate line
//   4  I/O error: an output file that cannot be written
#pragma once

#include <string>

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

/// Adds the subcommands `normalmap`, `cubemap` and `sample` to the cgpipe app.
void add_texture_commands(CLI::App& app);

}  // namespace cgprog
