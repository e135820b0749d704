// Height field -> normal map: any heights (NaN, Inf, huge) and any options give unit normals or
// finite fallbacks, never a crash; a NaN normal from finite heights is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "textures/normalmap.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 8) return 0;
  tex::HeightField hf;
  hf.width = 1 + data[0] % 64;
  hf.height = 1 + data[1] % 64;
  tex::NormalMapOptions o;
  o.kernel = static_cast<tex::Kernel>(data[2] % 4);
  o.border = static_cast<tex::Border>(data[3] % 2);
  o.green = static_cast<tex::Green>(data[4] % 2);
  float scale;
  std::memcpy(&scale, data + 4, 4);
  o.scale = scale;
  data += 8, size -= 8;
  hf.h.resize(static_cast<size_t>(hf.width) * hf.height);
  bool finite = std::isfinite(o.scale) && std::fabs(o.scale) < 1e6f;
  for (size_t i = 0; i < hf.h.size(); ++i) {
    float v = 0;
    if ((i + 1) * 4 <= size) std::memcpy(&v, data + i * 4, 4);
    if (!std::isfinite(v) || std::fabs(v) > 1e6f) finite = false;
    hf.h[i] = v;
  }
  try {
    const auto n = tex::normals_from_height(hf, o);
    if (n.size() != hf.h.size()) __builtin_trap();
    if (finite)
      for (const auto& v : n)
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) __builtin_trap();
  } catch (const tex::Error&) {
  }
  return 0;
}
