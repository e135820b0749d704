// Colour conversion to the framebuffer formats.
#pragma once

#include <cmath>
#include <cstdint>

namespace cgp::detail {

/// GL UNORM8 conversion: clamp to [0, 1], then floor(c * 255 + 0.5); NaN -> 0.
inline uint8_t to_unorm8(float c) {
  c = c > 0.0f ? c : 0.0f;  // NaN fails the comparison and becomes 0
  c = c < 1.0f ? c : 1.0f;
  return static_cast<uint8_t>(static_cast<int>(c * 255.0f + 0.5f));
}

}  // namespace cgp::detail
