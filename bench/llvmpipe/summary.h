// Median and spread of a run's frame times, shared by cgpipe_vs_llvmpipe and cgpipe_threads.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

namespace lpbench {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Summary {
  double median = 0, min = 0, max = 0, p25 = 0, p75 = 0;
};
/// Quartiles by linear interpolation between order statistics (an empty sample gives zeros).
inline Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double f) {
    const double x = f * static_cast<double>(v.size() - 1);
    const size_t i = static_cast<size_t>(x);
    const double t = x - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1 - t) + v[i + 1] * t : v[i];
  };
  s.median = q(0.5);
  s.p25 = q(0.25);
  s.p75 = q(0.75);
  s.min = v.front();
  s.max = v.back();
  return s;
}

}  // namespace lpbench
