#include "image_compare.h"

#include <cstdlib>

namespace lpbench {

std::vector<uint8_t> coverage_mask(const uint8_t* rgba, int width, int height) {
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<uint8_t> m(n);
  for (size_t i = 0; i < n; ++i) m[i] = rgba[4 * i] > 127 ? 1 : 0;
  return m;
}

std::vector<uint8_t> not_clear_mask(const uint8_t* rgba, int width, int height, const uint8_t clear[4]) {
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<uint8_t> m(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = rgba + 4 * i;
    m[i] = (p[0] != clear[0] || p[1] != clear[1] || p[2] != clear[2]) ? 1 : 0;
  }
  return m;
}

Diff compare(const uint8_t* a, const std::vector<uint8_t>& cov_a, const uint8_t* b, const std::vector<uint8_t>& cov_b,
             int width, int height) {
  Diff d;
  d.pixels = static_cast<uint64_t>(width) * height;
  uint64_t sum = 0;
  for (size_t i = 0; i < d.pixels; ++i) {
    d.covered_a += cov_a[i];
    d.covered_b += cov_b[i];
    if (cov_a[i] != cov_b[i]) {
      ++d.coverage_differs;
      continue;
    }
    if (!cov_a[i]) continue;
    ++d.compared;
    int m = 0;
    for (int c = 0; c < 3; ++c) {
      const int e = std::abs(static_cast<int>(a[4 * i + c]) - static_cast<int>(b[4 * i + c]));
      sum += static_cast<uint64_t>(e);
      if (e > m) m = e;
    }
    if (m > d.max_abs) d.max_abs = m;
    d.differ_any += m > 0;
    d.differ_gt1 += m > 1;
    d.differ_gt4 += m > 4;
  }
  d.mean_abs = d.compared ? static_cast<double>(sum) / (3.0 * static_cast<double>(d.compared)) : 0.0;
  return d;
}

}  // namespace lpbench
