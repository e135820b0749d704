// The CSV reader of `cgpipe sample` (programs/cmd_textures.h): any bytes either give coordinates
// (finite numbers, the right count per row) or the documented CommandError (exit code 3, the line
// number); each coordinate read is then sampled through a small cube map and the brick normal map,
// as `cgpipe sample` does, and must give the scalar reference's bits. The first byte picks 2D or
// cube and the sampler state.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "programs/cmd_textures.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"
#include "textures/sampler.h"
#include "textures/sampler_reference.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const tex::TextureCube cube = tex::make_normalization_cube(4, tex::Format::RGB8, tex::CubeEncoding::Toolkit);
  static const tex::Texture2D brick = tex::make_normal_map(tex::brick_height_field(16), {});
  const uint8_t mode = data[0];
  const bool is_cube = (mode & 1) != 0;
  const int components = is_cube ? 3 : 2;
  tex::SamplerState st;
  st.min_filter = static_cast<tex::Filter>((mode >> 1) % 6);
  st.mag_filter = (mode & 0x10) ? tex::Filter::Nearest : tex::Filter::Linear;
  st.wrap_s = st.wrap_t = static_cast<tex::Wrap>((mode >> 5) % 3);
  st.precision = (mode & 0x80) ? tex::Precision::Hardware : tex::Precision::Exact;

  std::istringstream in(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  cgprog::SampleCsvLimits limits;
  limits.max_rows = 256;  // keep each run small; the limit check itself is what is tested
  limits.max_line_length = 256;
  try {
    const auto rows = cgprog::read_sample_csv(in, components, limits);
    if (rows.size() > limits.max_rows) __builtin_trap();
    for (const auto& c : rows) {
      for (int i = 0; i < components; ++i)
        if (!std::isfinite(c[i])) __builtin_trap();
      // The vectorised fast path must give the scalar reference's bits.
      float r[4], ref[4];
      if (is_cube) {
        tex::SamplerCube s{.texture = &cube, .state = st, .method = tex::NormalizeMethod::CubeMap};
        tex::sampleCube(s, &c[0], &c[1], &c[2], 1, r, 0.0f);
        tex::detail::sampleCube_reference(s, &c[0], &c[1], &c[2], 1, ref, 0.0f);
      } else {
        tex::Sampler2D s{.texture = &brick, .state = st};
        tex::sample2D(s, &c[0], &c[1], 1, r, 0.0f);
        tex::detail::sample2D_reference(s, &c[0], &c[1], 1, ref, 0.0f);
      }
      for (int i = 0; i < 4; ++i)
        if (std::isnan(r[i]) || std::memcmp(&r[i], &ref[i], sizeof(float)) != 0) __builtin_trap();
    }
  } catch (const cgprog::CommandError& e) {
    if (e.exit_code != cgprog::kExitInput) __builtin_trap();
  }
  return 0;
}
