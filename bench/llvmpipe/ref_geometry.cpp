// Geometry and matrices of the Toolkit scenes for the reference renderer (spec §2).
#include <cmath>

#include "ref_scene.h"

namespace lpbench {

void make_wall(float h, std::vector<float>& v, std::vector<uint32_t>& idx) {
  v = {-h, -h, 0, 1, 0, 0,   // a
       h,  -h, 0, 1, 1, 0,   // b
       h,  h,  0, 1, 1, 1,   // c
       -h, h,  0, 1, 0, 1};  // d
  idx = {0, 1, 2, 0, 2, 3};
}

void make_torus_patch(int rings, int sides, std::vector<float>& v, std::vector<uint32_t>& idx) {
  v.clear();
  idx.clear();
  for (int i = 0; i < rings; ++i) {
    const uint32_t base = static_cast<uint32_t>(v.size() / 2);
    const float s0 = static_cast<float>(i) / static_cast<float>(rings);
    const float s1 = static_cast<float>(i + 1) / static_cast<float>(rings);
    for (int j = 0; j <= sides; ++j) {
      const float t = static_cast<float>(j) / static_cast<float>(sides);
      v.insert(v.end(), {s0, t, s1, t});
    }
    v.insert(v.end(), {s0, 0.0f, s1, 0.0f});  // the closing pair
    const int pairs = sides + 2;
    for (int k = 0; k + 1 < pairs; ++k) {
      const uint32_t a = base + 2 * k, b = a + 1, c = a + 3, d = a + 2;
      idx.insert(idx.end(), {a, b, c, a, c, d});
    }
  }
}

std::array<float, 16> perspective_look_at(double fovy, double aspect, double zn, double zf,
                                          const std::array<double, 3>& eye, const std::array<double, 3>& center,
                                          const std::array<double, 3>& up) {
  // Row-major 4x4 in double.
  double p[4][4] = {};
  const double f = 1.0 / std::tan(fovy * M_PI / 360.0);
  p[0][0] = f / aspect;
  p[1][1] = f;
  p[2][2] = (zf + zn) / (zn - zf);
  p[2][3] = 2.0 * zf * zn / (zn - zf);
  p[3][2] = -1.0;
  auto normalize = [](std::array<double, 3> a) {
    const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return std::array<double, 3>{a[0] / l, a[1] / l, a[2] / l};
  };
  auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const auto fw = normalize({center[0] - eye[0], center[1] - eye[1], center[2] - eye[2]});
  const auto s = normalize(cross(fw, up));
  const auto u = cross(s, fw);
  double vm[4][4] = {{s[0], s[1], s[2], 0}, {u[0], u[1], u[2], 0}, {-fw[0], -fw[1], -fw[2], 0}, {0, 0, 0, 1}};
  for (int r = 0; r < 3; ++r) vm[r][3] = -(vm[r][0] * eye[0] + vm[r][1] * eye[1] + vm[r][2] * eye[2]);
  std::array<float, 16> out{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      double acc = 0;
      for (int k = 0; k < 4; ++k) acc += p[r][k] * vm[k][c];
      out[c * 4 + r] = static_cast<float>(acc);
    }
  return out;
}

}  // namespace lpbench
