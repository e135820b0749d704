// tex::lod_log2 (textures/lod_log2.h), the level of detail's log2: the 16-lane form gives the
// scalar form's bits, both lie within half an ulp (and a hair) of log2 in double, and the special
// values are std::log2's.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "textures/lod_log2.h"

namespace {

/// |got - log2(x)| in ulps of the float nearest log2(x) (log2 in double: within 2^-52 of it).
double ulps(float got, float x) {
  const double want = std::log2(static_cast<double>(x));
  const float near = static_cast<float>(want);
  const double ulp = std::nextafter(std::fabs(near), std::numeric_limits<float>::infinity()) - std::fabs(near);
  return std::fabs(static_cast<double>(got) - want) / ulp;
}

TEST(LodLog2, VectorMatchesScalarAndIsWithinHalfAnUlp) {
  // Every 251st bit pattern of the positive floats (zero, subnormals, normals, inf, NaNs): 8.6
  // million values, 16 at a time, in runs that vary the lanes' mix of kinds.
  alignas(64) float in[16], out[16];
  int k = 0;
  double worst = 0.0;
  uint64_t checked = 0, off_by_rounding = 0;
  for (uint64_t b = 0; b <= 0xFFFFFFFFull; b += 251) {
    in[k++] = std::bit_cast<float>(static_cast<uint32_t>(b));
    if (k < 16) continue;
    k = 0;
    tex::lod_log2_16(in, out);
    for (int i = 0; i < 16; ++i) {
      const float x = in[i], s = tex::lod_log2(x);
      ASSERT_EQ(std::memcmp(&s, &out[i], 4), 0) << "lane " << i << ", x = " << x;
      if (!(x > 0.0f) || std::isinf(x)) {
        const float want = std::log2(x);
        ASSERT_EQ(std::memcmp(&s, &want, 4), 0) << "x = " << x;
        continue;
      }
      if (x == 1.0f) {
        ASSERT_EQ(s, 0.0f);
        continue;
      }
      const double u = ulps(s, x);
      worst = std::max(worst, u);
      off_by_rounding += s != static_cast<float>(std::log2(static_cast<double>(x)));
      ++checked;
    }
  }
  EXPECT_GT(checked, 4'000'000u);
  EXPECT_LE(worst, 0.5001) << "largest error in ulps";
  // Correctly rounded but for a few values near a rounding midpoint (85 of the 2^31 positive
  // floats when every one was checked).
  EXPECT_LT(off_by_rounding, checked / 100000);
}

TEST(LodLog2, ExactPowersAndSpecialValues) {
  for (int e = -149; e <= 127; ++e) {
    const float x = std::ldexp(1.0f, e);
    EXPECT_EQ(tex::lod_log2(x), static_cast<float>(e)) << "2^" << e;
  }
  EXPECT_EQ(tex::lod_log2(0.0f), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(tex::lod_log2(-0.0f), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(tex::lod_log2(std::numeric_limits<float>::infinity()), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(tex::lod_log2(-1.0f)));
  EXPECT_TRUE(std::isnan(tex::lod_log2(std::numeric_limits<float>::quiet_NaN())));
  // Never on the wrong side of the level boundaries lambda = 0, 1, 2 …, and rho just above 1
  // (minified) gives a lambda above 0.
  for (int e = 0; e < 8; ++e) {
    const float x = std::ldexp(1.0f, e);
    EXPECT_LE(tex::lod_log2(std::nextafter(x, 0.0f)), static_cast<float>(e));
    EXPECT_GE(tex::lod_log2(std::nextafter(x, 1e30f)), static_cast<float>(e));
  }
  EXPECT_GT(tex::lod_log2(std::nextafter(1.0f, 2.0f)), 0.0f);
}

}  // namespace
