// Normal maps from height fields (kernels, scale, borders, green convention) and the brick field.
#include <gtest/gtest.h>

#include <cmath>

#include "textures/normalmap.h"

namespace {

using tex::Kernel;

tex::HeightField field(int w, int h, auto f) {
  tex::HeightField hf;
  hf.width = w;
  hf.height = h;
  hf.h.resize(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) hf.h[static_cast<size_t>(y) * w + x] = static_cast<float>(f(x, y));
  return hf;
}

void expect_normal(const std::array<float, 3>& n, double x, double y, double z, const char* what) {
  const double len = std::sqrt(x * x + y * y + z * z);
  EXPECT_NEAR(n[0], x / len, 1e-6) << what;
  EXPECT_NEAR(n[1], y / len, 1e-6) << what;
  EXPECT_NEAR(n[2], z / len, 1e-6) << what;
}

constexpr Kernel kKernels[] = {Kernel::Forward, Kernel::Central, Kernel::Sobel, Kernel::Scharr};

TEST(NormalMap, PlaneGivesZ) {
  const auto hf = field(8, 8, [](int, int) { return 3.25; });
  for (Kernel k : kKernels) {
    const auto n = tex::normals_from_height(hf, {.kernel = k});
    for (const auto& v : n) expect_normal(v, 0, 0, 1, "plane");
  }
}

TEST(NormalMap, RampOfSlopeKInEveryKernel) {
  const double k = 0.75;
  const auto hs = field(16, 16, [&](int x, int) { return k * x; });
  const auto ht = field(16, 16, [&](int, int y) { return k * y; });
  for (Kernel kern : kKernels) {
    for (auto border : {tex::Border::Wrap, tex::Border::Clamp}) {
      const auto ns = tex::normals_from_height(hs, {.kernel = kern, .border = border});
      const auto up = tex::normals_from_height(ht, {.kernel = kern, .border = border});
      const auto down = tex::normals_from_height(ht, {.kernel = kern, .border = border, .green = tex::Green::Down});
      const auto scaled = tex::normals_from_height(hs, {.kernel = kern, .scale = 2.0f, .border = border});
      // Interior texels only: the ramp is not periodic.
      for (int y = 2; y < 13; ++y)
        for (int x = 2; x < 13; ++x) {
          const size_t i = static_cast<size_t>(y) * 16 + x;
          expect_normal(ns[i], -k, 0, 1, tex::to_string(kern).data());
          expect_normal(up[i], 0, -k, 1, "t ramp, green up");
          expect_normal(down[i], 0, k, 1, "t ramp, green down");
          expect_normal(scaled[i], -2 * k, 0, 1, "scale 2");
        }
    }
  }
}

TEST(NormalMap, BookForwardDifferenceAndBorders) {
  // n = (Hg − Hr, Hg − Ha, 1)/|…| with Hr = right neighbour, Ha = next row; check one texel by hand.
  const auto hf = field(4, 4, [](int x, int y) { return x * x + 2 * y; });
  const auto n = tex::normals_from_height(hf, {});
  // At (1, 2): Hg = 5, Hr = 8, Ha = 7.
  expect_normal(n[2 * 4 + 1], 5 - 8, 5 - 7, 1, "forward (1,2)");
  // Last column with wrap: Hr is column 0: Hg = 9 + 2y, Hr = 2y -> +9; with clamp Hr = Hg -> 0.
  const auto nc = tex::normals_from_height(hf, {.border = tex::Border::Clamp});
  expect_normal(n[1 * 4 + 3], 9, -2, 1, "wrap last column");
  expect_normal(nc[1 * 4 + 3], 0, -2, 1, "clamp last column");
  EXPECT_THROW(tex::normals_from_height(tex::HeightField{2, 2, {0, 0, 0}}, {}), tex::Error);
}

TEST(NormalMap, TextureEncodingAndMips) {
  const auto hf = field(16, 8, [](int, int) { return 0.0; });
  const auto t = tex::make_normal_map(hf, {}, tex::Format::RGB8);
  ASSERT_EQ(t.levels(), 5);  // 16x8, 8x4, 4x2, 2x1, 1x1
  for (int l = 0; l < t.levels(); ++l)
    for (size_t i = 0; i < t.level(l).data.size(); i += 3) {
      // round(255 * 0.5) = 127.5 -> 128 (half up); round(255 * 1) = 255.
      EXPECT_EQ(t.level(l).data[i], 128);
      EXPECT_EQ(t.level(l).data[i + 1], 128);
      EXPECT_EQ(t.level(l).data[i + 2], 255);
    }
  const auto f = tex::make_normal_map(hf, {}, tex::Format::RGB32F, false);
  EXPECT_EQ(f.levels(), 1);
  EXPECT_EQ(f.texel(0, 3, 3), (std::array<float, 4>{0.5f, 0.5f, 1.0f, 1.0f}));
  EXPECT_THROW(tex::make_normal_map(hf, {}, tex::Format::RGBA8), tex::Error);
}

std::vector<double> row_average(const tex::HeightField& hf) {
  std::vector<double> r(hf.height, 0.0);
  for (int y = 0; y < hf.height; ++y) {
    for (int x = 0; x < hf.width; ++x) r[y] += hf.at(x, y);
    r[y] /= hf.width;
  }
  return r;
}

/// Rows where the row average is a local minimum (periodic), deep enough to be a groove.
std::vector<int> groove_rows(const std::vector<double>& r, double threshold) {
  std::vector<int> m;
  const int n = static_cast<int>(r.size());
  for (int y = 0; y < n; ++y) {
    const double a = r[(y + n - 1) % n], b = r[y], c = r[(y + 1) % n];
    if (b < threshold && b <= a && b < c) m.push_back(y);
  }
  return m;
}

TEST(BrickField, EightCoursesSixteenApartAt128) {
  const auto hf = tex::brick_height_field(128);
  ASSERT_EQ(hf.width, 128);
  const auto rows = groove_rows(row_average(hf), -1.5);
  ASSERT_EQ(rows.size(), 8u);
  // Spec §4: grooves at rows ≈ 9–11, 26–27, 42–44, 58–60, 75–77, 91–93, 108–109, 125–126.
  EXPECT_GE(rows[0], 8);
  EXPECT_LE(rows[0], 12);
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_GE(rows[i] - rows[i - 1], 14);
    EXPECT_LE(rows[i] - rows[i - 1], 18);
  }
  // Groove depth about 2.5 texel units below the brick face.
  float lo = 0, hi = -10;
  for (float h : hf.h) lo = std::min(lo, h), hi = std::max(hi, h);
  EXPECT_GT(lo, -3.6f);
  EXPECT_LT(lo, -2.0f);
  EXPECT_GT(hi, -0.5f);
  EXPECT_LT(hi, 1.0f);
}

TEST(BrickField, BricksAlternateByHalfABrick) {
  const auto hf = tex::brick_height_field(128);
  const auto rows = groove_rows(row_average(hf), -1.5);
  ASSERT_GE(rows.size(), 3u);
  auto joints = [&](int y) {
    std::vector<int> j;  // first column of each vertical groove along row y
    for (int x = 0; x < 128; ++x)
      if (hf.at(x, y) < -2.0f && hf.at((x + 127) % 128, y) >= -2.0f) j.push_back(x);
    return j;
  };
  const auto a = joints((rows[0] + rows[1]) / 2), b = joints((rows[1] + rows[2]) / 2);
  ASSERT_EQ(a.size(), 3u);  // bricks of 128 / 3 ≈ 43 texels
  ASSERT_EQ(b.size(), 3u);
  for (size_t i = 1; i < 3; ++i) {
    EXPECT_NEAR(a[i] - a[i - 1], 128.0 / 3, 1.5);
    EXPECT_NEAR(b[i] - b[i - 1], 128.0 / 3, 1.5);
  }
  const int shift = ((b[0] - a[0]) % 43 + 43) % 43;
  EXPECT_NEAR(shift, 21.3, 1.5);
}

TEST(BrickField, DeterministicAndScalesWithSize) {
  EXPECT_EQ(tex::brick_height_field(64).h, tex::brick_height_field(64).h);
  const auto big = tex::brick_height_field(256);
  const auto rows = groove_rows(row_average(big), -3.0);
  ASSERT_EQ(rows.size(), 8u);
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_NEAR(rows[i] - rows[i - 1], 32, 2);
  EXPECT_THROW(tex::brick_height_field(4), tex::Error);
  // It makes a normal map with 8 levels whose untilted brick faces are flat, (128, 128, 255): the
  // Toolkit's map is flat at 6373 of 16384 texels; ask for a similar share, and for relief elsewhere.
  const auto t = tex::make_normal_map(tex::brick_height_field(128), {}, tex::Format::RGB8);
  EXPECT_EQ(t.levels(), 8);
  int flat = 0;
  const auto& d = t.level(0).data;
  for (size_t i = 0; i < d.size(); i += 3) flat += d[i] == 128 && d[i + 1] == 128 && d[i + 2] == 255;
  EXPECT_GT(flat, 16384 / 5);
  EXPECT_LT(flat, 16384 * 3 / 5);
}

TEST(BrickField, FlatAtTheSpecsProbePoints) {
  // Spec §6.3: the texels around uv (0.5, 0.5) and uv (0, 0.5) are flat brick faces at levels 0 and
  // 1; the scene tests read the wall's centre pixel there. Exactly the flat normal (128, 128, 255).
  const auto t = tex::make_normal_map(tex::brick_height_field(128), {}, tex::Format::RGB8);
  auto expect_flat = [&](int level, int cx, int cy, int r) {
    const auto& L = t.level(level);
    for (int y = cy - r; y <= cy + r; ++y)
      for (int x = cx - r; x <= cx + r; ++x) {
        const int xi = (x + L.width) % L.width;
        const uint8_t* b = L.data.data() + (static_cast<size_t>(y) * L.width + xi) * 3;
        EXPECT_EQ(b[0], 128) << "level " << level << " texel " << xi << "," << y;
        EXPECT_EQ(b[1], 128) << "level " << level << " texel " << xi << "," << y;
        EXPECT_EQ(b[2], 255) << "level " << level << " texel " << xi << "," << y;
      }
  };
  expect_flat(0, 64, 64, 2);
  expect_flat(0, 0, 64, 2);
  expect_flat(1, 32, 32, 1);
  expect_flat(1, 0, 32, 1);
}

TEST(Names, NormalMapEnums) {
  for (auto name : {"forward", "central", "sobel", "scharr"}) {
    Kernel k{};
    ASSERT_TRUE(tex::parse(name, k));
    EXPECT_EQ(tex::to_string(k), name);
  }
  tex::Border b{};
  ASSERT_TRUE(tex::parse("clamp", b));
  EXPECT_EQ(b, tex::Border::Clamp);
  EXPECT_EQ(tex::to_string(tex::Border::Wrap), "wrap");
  tex::Green g{};
  ASSERT_TRUE(tex::parse("down", g));
  EXPECT_EQ(g, tex::Green::Down);
  EXPECT_EQ(tex::to_string(tex::Green::Up), "up");
  EXPECT_FALSE(tex::parse("directx", g));
}

}  // namespace
