// Math normalization methods: each against the double reference, with the bound its precision
// implies, and the rounding helpers against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "textures/normalizers.h"

using tex::MathNormalize;

namespace {

double angle_degrees(const std::array<float, 3>& a, const std::array<double, 3>& ref) {
  const double la = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
  const double d = (a[0] * ref[0] + a[1] * ref[1] + a[2] * ref[2]) / la;
  return std::acos(std::fmin(1.0, std::fmax(-1.0, d))) * 180.0 / M_PI;
}

std::array<double, 3> exact(double x, double y, double z) {
  const double l = std::sqrt(x * x + y * y + z * z);
  return {x / l, y / l, z / l};
}

}  // namespace

TEST(RoundToHalf, HandValues) {
  EXPECT_EQ(tex::round_to_half(1.0f), 1.0f);
  EXPECT_EQ(tex::round_to_half(1.0f + 0x1p-11f), 1.0f);           // tie -> even (1.0)
  EXPECT_EQ(tex::round_to_half(1.0f + 3 * 0x1p-11f), 1.0f + 0x1p-9f);  // tie -> even (1 + 2^-9)
  EXPECT_EQ(tex::round_to_half(65504.0f), 65504.0f);
  EXPECT_EQ(tex::round_to_half(65519.0f), 65504.0f);
  EXPECT_TRUE(std::isinf(tex::round_to_half(65520.0f)));
  EXPECT_EQ(tex::round_to_half(0x1p-24f), 0x1p-24f);  // smallest subnormal
  EXPECT_EQ(tex::round_to_half(0x1p-26f), 0.0f);
  EXPECT_TRUE(std::isnan(tex::round_to_half(NAN)));
}

TEST(RoundToFixed, HandValues) {
  EXPECT_EQ(tex::round_to_fixed(0.5f), 0.5f);
  EXPECT_EQ(tex::round_to_fixed(1.0f / 3.0f), 341.0f / 1024.0f);
  EXPECT_EQ(tex::round_to_fixed(5.0f), 2047.0f / 1024.0f);
  EXPECT_EQ(tex::round_to_fixed(-5.0f), -2.0f);
  EXPECT_EQ(tex::round_to_fixed(NAN), 0.0f);
}

TEST(MathNormalize, NamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(MathNormalize::None); ++i) {
    MathNormalize m{};
    ASSERT_TRUE(tex::parse(tex::to_string(static_cast<MathNormalize>(i)), m));
    EXPECT_EQ(static_cast<int>(m), i);
  }
  MathNormalize m{};
  EXPECT_FALSE(tex::parse("sqrt", m));
}

TEST(MathNormalize, SeedVectorWithinEachMethodsBound) {
  // The seed notes' example, v = (3, 1.5, 0.9): n = (0.8639, 0.4319, 0.2592) (spec §6.1).
  const auto ref = exact(3, 1.5, 0.9);
  EXPECT_NEAR(ref[0], 0.8639, 1e-4);
  struct Case { MathNormalize m; double max_degrees; };
  const Case cases[] = {
      {MathNormalize::Float, 1e-5},  {MathNormalize::Reference, 1e-5}, {MathNormalize::RsqrtNewton, 1e-4},
      {MathNormalize::BitTrick, 1e-4}, {MathNormalize::Half, 0.2},       {MathNormalize::RsqrtEstimate, 1e-4},
  };
  for (const auto& c : cases) {
    const auto n = tex::normalize_one(c.m, 3.0f, 1.5f, 0.9f);
    EXPECT_LT(angle_degrees(n, ref), c.max_degrees) << tex::to_string(c.m);
  }
  // Lengths: the estimate has ~12 bits, bit trick + Newton about 0.2 %, the rest near 1 ulp.
  auto len = [](const std::array<float, 3>& n) { return std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]); };
  EXPECT_NEAR(len(tex::normalize_one(MathNormalize::Float, 3, 1.5f, 0.9f)), 1.0, 3e-7);
  EXPECT_NEAR(len(tex::normalize_one(MathNormalize::RsqrtEstimate, 3, 1.5f, 0.9f)), 1.0, 1.0 / 2048);
  EXPECT_NEAR(len(tex::normalize_one(MathNormalize::BitTrick, 3, 1.5f, 0.9f)), 1.0, 2e-3);
  EXPECT_NEAR(len(tex::normalize_one(MathNormalize::Half, 3, 1.5f, 0.9f)), 1.0, 2e-3);
}

TEST(MathNormalize, FixedSaturatesOutsideItsRange) {
  // A vector with |v| > 2 cannot be held in s1.10: fixed-point normalize is not a unit vector.
  const auto n = tex::normalize_one(MathNormalize::Fixed, 3.0f, 1.5f, 0.9f);
  EXPECT_GT(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.2);
  // Inside the range it is close: (0.6, 0.8, 0) has length 1.
  const auto m = tex::normalize_one(MathNormalize::Fixed, 0.6f, 0.8f, 0.0f);
  EXPECT_NEAR(m[0], 0.6, 4.0 / 1024);
  EXPECT_NEAR(m[1], 0.8, 4.0 / 1024);
}

TEST(MathNormalize, ReferenceHandlesExtremeLengths) {
  for (float s : {1e-30f, 1e-40f, 1e30f, 1e38f}) {  // 3 * 1e38 is still finite
    const auto n = tex::normalize_one(MathNormalize::Reference, 3 * s, 1.5f * s, 0.9f * s);
    const auto ref = exact(3, 1.5, 0.9);
    EXPECT_NEAR(n[0], ref[0], 1e-6) << s;
    EXPECT_NEAR(n[2], ref[2], 1e-6) << s;
  }
  const auto z = tex::normalize_one(MathNormalize::Reference, 0, 0, 0);
  EXPECT_EQ(z[0], 0.0f);
  EXPECT_EQ(z[1], 0.0f);
  EXPECT_EQ(z[2], 0.0f);
}

TEST(MathNormalize, BatchEqualsOne) {
  const float x[5] = {3, -1, 0.5f, 1e-3f, 7}, y[5] = {1.5f, 2, -0.25f, 2e-3f, 0}, z[5] = {0.9f, 0, 4, -1e-3f, 1};
  for (int i = 0; i <= static_cast<int>(MathNormalize::None); ++i) {
    const auto m = static_cast<MathNormalize>(i);
    float nx[5], ny[5], nz[5];
    tex::normalize_batch(m, x, y, z, 5, nx, ny, nz);
    for (int k = 0; k < 5; ++k) {
      const auto r = tex::normalize_one(m, x[k], y[k], z[k]);
      EXPECT_EQ(nx[k], r[0]);
      EXPECT_EQ(ny[k], r[1]);
      EXPECT_EQ(nz[k], r[2]);
    }
  }
}

// normalize_batch runs 16 lanes at a time (the tail per vector): the same bits as normalize_one
// for every method, on random vectors and the hard ones (zero, tiny, subnormal, huge, inf, NaN,
// values at fp16 and fixed rounding edges), in place too, and range-compressed as the sampler wants.
TEST(MathNormalize, BatchEqualsOneBitForBit) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  const float special[] = {0.0f,    -0.0f,     1e-30f,      -3e-39f,   65504.0f,      65520.0f, 1e30f,
                           -1e38f,  INFINITY,  -INFINITY,   NAN,       0x1p-14f,      0x1p-25f, 0.5f / 1024,
                           -1.5f / 1024, 1.9995f, -2.0f,    2047.5f / 1024, 6e-5f, 1.0f, -1.0f};
  constexpr int n = 16 * 40 + 7;
  std::vector<float> x(n), y(n), z(n);
  for (int i = 0; i < n; ++i) {
    x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);
    const int k = static_cast<int>(rng() % 6);
    if (k == 0) x[i] = special[rng() % std::size(special)];
    if (k == 1) y[i] = special[rng() % std::size(special)], z[i] = special[rng() % std::size(special)];
    if (k == 2) x[i] *= 1e-20f, y[i] *= 1e-20f, z[i] *= 1e-20f;
    if (k == 3) x[i] = y[i] = z[i] = 0.0f;
  }
  for (int mi = 0; mi <= static_cast<int>(MathNormalize::None); ++mi) {
    const auto m = static_cast<MathNormalize>(mi);
    std::vector<float> nx(n), ny(n), nz(n);
    tex::normalize_batch(m, x.data(), y.data(), z.data(), n, nx.data(), ny.data(), nz.data());
    std::vector<float> ix = x, iy = y, iz = z;  // in place
    tex::normalize_batch(m, ix.data(), iy.data(), iz.data(), n, ix.data(), iy.data(), iz.data());
    std::vector<float> rgba(4 * n);  // the sampler's range-compressed form
    tex::normalize_batch_rgba(m, x.data(), y.data(), z.data(), n, rgba.data());
    for (int i = 0; i < n; ++i) {
      const auto r = tex::normalize_one(m, x[i], y[i], z[i]);
      const float got[6] = {nx[i], ny[i], nz[i], ix[i], iy[i], iz[i]};
      for (int c = 0; c < 6; ++c)
        ASSERT_EQ(std::memcmp(&got[c], &r[c % 3], 4), 0)
            << tex::to_string(m) << " vector " << i << " (" << x[i] << ", " << y[i] << ", " << z[i] << ") component "
            << c % 3 << ": batch " << got[c] << ", one " << r[c % 3];
      for (int c = 0; c < 3; ++c) {
        const float want = 0.5f * r[c] + 0.5f;
        ASSERT_EQ(std::memcmp(&rgba[c * n + i], &want, 4), 0) << tex::to_string(m) << " rgba, vector " << i;
      }
      ASSERT_EQ(rgba[3 * n + i], 1.0f);
    }
  }
}
