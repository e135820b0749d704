// Internal to textures/: encoding and decoding of one channel value, shared by texture.cpp,
// sampler.cpp, normcube.cpp and normalmap.cpp. Not part of the contract.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "texture.h"

namespace tex::detail {

/// UNORM encode with round to nearest (ties away from zero) of clamp(v, 0, 1) * max; NaN -> 0.
inline uint32_t encode_unorm(double v, uint32_t max) {
  if (!(v > 0.0)) return 0;
  if (v >= 1.0) return max;
  return static_cast<uint32_t>(std::floor(v * max + 0.5));
}

/// Write one channel value `v` into channel c of the texel at `p` in `format`.
inline void store_channel(Format format, uint8_t* p, int c, double v) {
  switch (bytes_per_channel(format)) {
    case 1: p[c] = static_cast<uint8_t>(encode_unorm(v, 255)); break;
    case 2: {
      const uint16_t u = static_cast<uint16_t>(encode_unorm(v, 65535));
      std::memcpy(p + 2 * c, &u, 2);
      break;
    }
    default: {
      const float f = static_cast<float>(v);
      std::memcpy(p + 4 * c, &f, 4);
      break;
    }
  }
}

/// Channel c of the texel at `p` decoded to float (byte / 255, u16 / 65535, or the float).
inline float load_channel(Format format, const uint8_t* p, int c) {
  switch (bytes_per_channel(format)) {
    case 1: return static_cast<float>(p[c]) / 255.0f;
    case 2: {
      uint16_t u;
      std::memcpy(&u, p + 2 * c, 2);
      return static_cast<float>(u) / 65535.0f;
    }
    default: {
      float f;
      std::memcpy(&f, p + 4 * c, 4);
      return f;
    }
  }
}

/// sRGB EOTF (IEC 61966-2-1) of an 8-bit code, as a 256-entry table.
const float* srgb_to_linear_table();

}  // namespace tex::detail
