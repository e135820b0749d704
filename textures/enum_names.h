// Internal to textures/*.cpp: enum <-> name tables for the to_string / parse functions every
// option enum has (the CLI, scene files and reports all use these names).
#pragma once

#include <cstddef>
#include <string_view>

namespace tex::detail {

/// Set e to the enum whose name is s (names[i] names value i); false if none is.
template <class E, size_t N>
bool parse_in(const std::string_view (&names)[N], std::string_view s, E& e) {
  for (size_t i = 0; i < N; ++i)
    if (names[i] == s) {
      e = static_cast<E>(i);
      return true;
    }
  return false;
}

/// The name of e, or "unknown" for a value outside the table.
template <class E, size_t N>
std::string_view name_of(const std::string_view (&names)[N], E e) {
  const auto i = static_cast<size_t>(e);
  return i < N ? names[i] : std::string_view("unknown");
}

}  // namespace tex::detail
