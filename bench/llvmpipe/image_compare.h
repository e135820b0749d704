// Image comparison for the bench: coverage masks and colour differences of two RGBA8 images of
// one size (rows bottom-up in both; only RGB is compared, alpha is not displayed by the Toolkit).
#pragma once

#include <cstdint>
#include <vector>

namespace lpbench {

/// 1 where a coverage-only render (clear black, flat white program) is white.
std::vector<uint8_t> coverage_mask(const uint8_t* rgba, int width, int height);
/// 1 where the image differs from the clear colour `clear` (RGB). For the Chapter 8 scenes this equals
/// the coverage mask: the shaded colours have r = g = b (wall) or r >= g (specular wall, torus), and
/// the clear colour (26, 77, 153) has neither.
std::vector<uint8_t> not_clear_mask(const uint8_t* rgba, int width, int height, const uint8_t clear[4]);

struct Diff {
  uint64_t pixels = 0;            ///< width * height
  uint64_t covered_a = 0, covered_b = 0;
  uint64_t coverage_differs = 0;  ///< pixels covered in exactly one image
  uint64_t compared = 0;          ///< pixels covered in both: the colour statistics are over these
  int max_abs = 0;                ///< largest |a − b| over RGB channels, in 1/255
  double mean_abs = 0;            ///< mean |a − b| over RGB channels of compared pixels
  uint64_t differ_any = 0;        ///< compared pixels with any channel differing
  uint64_t differ_gt1 = 0;        ///< compared pixels with a channel differing by more than 1
  uint64_t differ_gt4 = 0;        ///< … by more than 4
};
Diff compare(const uint8_t* a, const std::vector<uint8_t>& cov_a, const uint8_t* b, const std::vector<uint8_t>& cov_b,
             int width, int height);

}  // namespace lpbench
