// Cube maps: face selection (GL 4.6 Table 8.19 and the tie rule), the normalization cube map's
// bytes (spec §3, §6.2), the texCUBE example (§6.1), seamless filtering, normalize methods.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

#include "pipeline/counters.h"
#include "textures/normalizers.h"
#include "textures/normcube.h"
#include "textures/sampler.h"

namespace {

using tex::CubeFace;

std::array<float, 4> cube1(const tex::SamplerCube& s, float x, float y, float z) {
  float out[4];
  tex::sampleCube(s, &x, &y, &z, 1, out);
  return {out[0], out[1], out[2], out[3]};
}

std::array<uint8_t, 3> bytes(const tex::TextureCube& c, CubeFace f, int x, int y) {
  const auto& l = c.face(f).level(0);
  const uint8_t* p = l.data.data() + (static_cast<size_t>(y) * l.width + x) * 3;
  return {p[0], p[1], p[2]};
}

TEST(CubeFaceSelection, MajorAxes) {
  struct Case { float x, y, z; int face; };
  const Case cases[] = {{1, 0, 0, 0}, {-1, 0, 0, 1}, {0, 1, 0, 2}, {0, -1, 0, 3}, {0, 0, 1, 4}, {0, 0, -1, 5}};
  for (const auto& c : cases) {
    const auto r = tex::cube_face_coord(c.x, c.y, c.z);
    EXPECT_EQ(r.face, c.face);
    EXPECT_EQ(r.s, 0.5f);
    EXPECT_EQ(r.t, 0.5f);
  }
}

TEST(CubeFaceSelection, TableSigns) {
  // (sc, tc) per Table 8.19, s = (sc/|ma| + 1)/2, worked by hand.
  struct Case { float x, y, z; int face; float s, t; };
  const Case cases[] = {
      {1, 0.5f, 0.25f, 0, 0.375f, 0.25f},    // +X: sc = -rz, tc = -ry
      {-1, 0.5f, 0.25f, 1, 0.625f, 0.25f},   // -X: sc = +rz, tc = -ry
      {0.25f, 1, 0.5f, 2, 0.625f, 0.75f},    // +Y: sc = +rx, tc = +rz
      {0.25f, -1, 0.5f, 3, 0.625f, 0.25f},   // -Y: sc = +rx, tc = -rz
      {0.25f, 0.5f, 1, 4, 0.625f, 0.25f},    // +Z: sc = +rx, tc = -ry
      {0.25f, 0.5f, -1, 5, 0.375f, 0.25f},   // -Z: sc = -rx, tc = -ry
  };
  for (const auto& c : cases) {
    const auto r = tex::cube_face_coord(c.x, c.y, c.z);
    EXPECT_EQ(r.face, c.face) << c.x << "," << c.y << "," << c.z;
    EXPECT_FLOAT_EQ(r.s, c.s);
    EXPECT_FLOAT_EQ(r.t, c.t);
  }
}

TEST(CubeFaceSelection, TiesZBeforeYBeforeX) {
  EXPECT_EQ(tex::cube_face_coord(1, 1, 0).face, 2);     // x = y: Y
  EXPECT_EQ(tex::cube_face_coord(-1, -1, 0).face, 3);
  EXPECT_EQ(tex::cube_face_coord(1, 0, 1).face, 4);     // x = z: Z
  EXPECT_EQ(tex::cube_face_coord(-1, 0, -1).face, 5);
  EXPECT_EQ(tex::cube_face_coord(0, 1, -1).face, 5);    // y = z: Z
  EXPECT_EQ(tex::cube_face_coord(1, 1, 1).face, 4);     // corner: Z
  EXPECT_EQ(tex::cube_face_coord(-1, 1, -1).face, 5);
  EXPECT_EQ(tex::cube_face_coord(2, -2, 1).face, 3);    // x = y > z
  // Edge: s or t at exactly 0 or 1.
  const auto e = tex::cube_face_coord(1, 1, 0);  // +Y: sc = rx = 1 → s = 1, tc = rz = 0 → t = 0.5
  EXPECT_EQ(e.s, 1.0f);
  EXPECT_EQ(e.t, 0.5f);
}

TEST(CubeFaceSelection, ZeroAndNaNGivePosZCentre) {
  for (const auto& v : {std::array<float, 3>{0, 0, 0}, {-0.0f, 0, -0.0f}, {NAN, 1, 0}, {0, 0, NAN}}) {
    const auto r = tex::cube_face_coord(v[0], v[1], v[2]);
    EXPECT_EQ(r.face, 4);
    EXPECT_EQ(r.s, 0.5f);
    EXPECT_EQ(r.t, 0.5f);
  }
}

TEST(NormalizationCube, SpecTexelBytes) {
  const auto c = tex::make_normalization_cube(32);
  using B = std::array<uint8_t, 3>;
  EXPECT_EQ(bytes(c, CubeFace::PosX, 0, 0), (B{202, 200, 200}));
  EXPECT_EQ(bytes(c, CubeFace::PosX, 15, 15), (B{254, 131, 131}));
  EXPECT_EQ(bytes(c, CubeFace::PosX, 16, 16), (B{254, 124, 124}));
  EXPECT_EQ(bytes(c, CubeFace::PosZ, 15, 16), (B{124, 124, 254}));
  EXPECT_EQ(bytes(c, CubeFace::PosY, 31, 31), (B{200, 202, 200}));
  EXPECT_EQ(bytes(c, CubeFace::NegZ, 0, 31), (B{200, 55, 53}));
}

TEST(NormalizationCube, BytesRangeAndFloatArithmeticAgree) {
  // The spec: bytes 1 … 254. And the Toolkit's float arithmetic gives the same bytes as double,
  // so the choice of arithmetic cannot change any of the 18432 bytes.
  const auto c = tex::make_normalization_cube(32);
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const float sc = 2.0f * (static_cast<float>(x) + 0.5f) / 32.0f - 1.0f;
        const float tc = 2.0f * (static_cast<float>(y) + 0.5f) / 32.0f - 1.0f;
        float v[3];
        switch (f) {
          case 0: v[0] = 1, v[1] = -tc, v[2] = -sc; break;
          case 1: v[0] = -1, v[1] = -tc, v[2] = sc; break;
          case 2: v[0] = sc, v[1] = 1, v[2] = tc; break;
          case 3: v[0] = sc, v[1] = -1, v[2] = -tc; break;
          case 4: v[0] = sc, v[1] = -tc, v[2] = 1; break;
          default: v[0] = -sc, v[1] = -tc, v[2] = -1; break;
        }
        const float inv = 1.0f / std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        const auto b = bytes(c, static_cast<CubeFace>(f), x, y);
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(b[k], 1);
          EXPECT_LE(b[k], 254);
          EXPECT_EQ(b[k], static_cast<int>(128.0f + 127.0f * (v[k] * inv))) << f << " " << x << " " << y;
        }
      }
}

TEST(NormalizationCube, TexelDirectionsInvertTheFaceTable) {
  for (int f = 0; f < 6; ++f)
    for (int y = 0; y < 32; y += 5)
      for (int x = 0; x < 32; x += 3) {
        const auto d = tex::cube_texel_direction(static_cast<CubeFace>(f), x, y, 32);
        const auto r = tex::cube_face_coord(static_cast<float>(d[0]), static_cast<float>(d[1]),
                                            static_cast<float>(d[2]));
        EXPECT_EQ(r.face, f);
        EXPECT_NEAR(r.s, (x + 0.5) / 32.0, 1e-6);
        EXPECT_NEAR(r.t, (y + 0.5) / 32.0, 1e-6);
      }
}

TEST(NormalizationCube, OtherEncodingsAndSizes) {
  // +X texel (16, 16) of 32: v = (1, -1/32, -1/32); n = v / sqrt(1 + 2/1024).
  const double len = std::sqrt(1.0 + 2.0 / 1024.0);
  const double nx = 1.0 / len, ny = -(1.0 / 32.0) / len;
  const auto c8 = tex::make_normalization_cube(32, tex::Format::RGB8, tex::CubeEncoding::Nearest);
  EXPECT_EQ(bytes(c8, CubeFace::PosX, 16, 16),
            (std::array<uint8_t, 3>{static_cast<uint8_t>(std::lround(255 * (0.5 * nx + 0.5))),
                                    static_cast<uint8_t>(std::lround(255 * (0.5 * ny + 0.5))),
                                    static_cast<uint8_t>(std::lround(255 * (0.5 * ny + 0.5)))}));
  const auto cf = tex::make_normalization_cube(32, tex::Format::RGB32F, tex::CubeEncoding::Nearest);
  const auto t = cf.face(CubeFace::PosX).texel(0, 16, 16);
  EXPECT_NEAR(t[0], 0.5 * nx + 0.5, 1e-7);
  EXPECT_NEAR(t[1], 0.5 * ny + 0.5, 1e-7);
  EXPECT_NEAR(t[2], 0.5 * ny + 0.5, 1e-7);
  const auto c16 = tex::make_normalization_cube(8, tex::Format::RGB16, tex::CubeEncoding::Nearest, true);
  EXPECT_EQ(c16.face(0).levels(), 4);
  EXPECT_EQ(c16.format(), tex::Format::RGB16);
  const auto c1 = tex::make_normalization_cube(1);
  EXPECT_EQ(bytes(c1, CubeFace::NegY, 0, 0), (std::array<uint8_t, 3>{128, 1, 128}));  // n = (0, -1, 0)
  EXPECT_THROW(tex::make_normalization_cube(0), tex::Error);
  EXPECT_THROW(tex::make_normalization_cube(4097), tex::Error);
  EXPECT_THROW(tex::make_normalization_cube(8, tex::Format::RGB16, tex::CubeEncoding::Toolkit), tex::Error);
  EXPECT_THROW(tex::make_normalization_cube(8, tex::Format::RGBA8, tex::CubeEncoding::Nearest), tex::Error);
}

TEST(CubeSampling, TexCubeExampleSection61) {
  const auto c = tex::make_normalization_cube(32);
  tex::SamplerCube s{.texture = &c};
  const auto cc = tex::cube_face_coord(3.0f, 1.5f, 0.9f);
  EXPECT_EQ(cc.face, 0);
  EXPECT_NEAR(cc.s, 0.35f, 1e-6);
  EXPECT_NEAR(cc.t, 0.25f, 1e-6);
  const auto r = cube1(s, 3.0f, 1.5f, 0.9f);
  EXPECT_NEAR(r[0], 0.9296, 1e-4);
  EXPECT_NEAR(r[1], 0.7151, 1e-4);
  EXPECT_NEAR(r[2], 0.6286, 1e-4);
  EXPECT_EQ(r[3], 1.0f);
  // The same lookup scaled: the direction's length does not matter.
  const auto r2 = cube1(s, 30.0f, 15.0f, 9.0f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r2[k], r[k], 1e-6);
  // Hardware precision within its documented bound of the exact result.
  s.state.precision = tex::Precision::Hardware;
  const auto h = cube1(s, 3.0f, 1.5f, 0.9f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(h[k], r[k], tex::kHardwareBilinearBound + 1e-6);
}

TEST(CubeSampling, Scene21CentrePixelSection64) {
  // Spec §6.4: L̂ = (−0.7208, −0.6225, 0.3048) through the cube map gives (−0.7177, −0.6211, 0.3020)
  // after expand(), from face −X.
  const auto c = tex::make_normalization_cube(32);
  tex::SamplerCube s{.texture = &c};
  EXPECT_EQ(tex::cube_face_coord(-0.7208f, -0.6225f, 0.3048f).face, 1);
  const auto r = cube1(s, -0.7208f, -0.6225f, 0.3048f);
  EXPECT_NEAR(2.0f * r[0] - 1.0f, -0.7177f, 2e-4);
  EXPECT_NEAR(2.0f * r[1] - 1.0f, -0.6211f, 2e-4);
  EXPECT_NEAR(2.0f * r[2] - 1.0f, 0.3020f, 2e-4);
}

TEST(CubeSampling, SeamlessIsContinuousAcrossAnEdgeAndClampIsNot) {
  const auto c = tex::make_normalization_cube(32);
  tex::SamplerCube s{.texture = &c};
  // Either side of the +X / +Z edge (x = z).
  const float ax = 1.0f, ay = 0.1f, az = 0.999f;
  ASSERT_EQ(tex::cube_face_coord(ax, ay, az).face, 0);
  ASSERT_EQ(tex::cube_face_coord(az, ay, ax).face, 4);
  auto diff = [&](const tex::SamplerCube& sm) {
    const auto a = cube1(sm, ax, ay, az), b = cube1(sm, az, ay, ax);
    float d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::fabs(a[k] - b[k]));
    return d;
  };
  EXPECT_GT(diff(s), 0.005f);  // clamp to edge: one texel apart on two faces
  s.state.seamless = true;
  EXPECT_LT(diff(s), 0.002f);
  // Near a corner the missing texel is the average of the three others: close to normalize(1,1,1).
  const float e = static_cast<float>(0.5 * (1.0 / std::sqrt(3.0)) + 0.5);
  const auto r = cube1(s, 1.0f, 0.999f, 0.998f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r[k], e, 0.01f);
  s.state.precision = tex::Precision::Hardware;
  const auto h = cube1(s, 1.0f, 0.999f, 0.998f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(h[k], r[k], tex::kHardwareBilinearBound + 1e-6);
}

TEST(CubeSampling, ZeroVectorIsPosZCentre) {
  const auto c = tex::make_normalization_cube(32);
  tex::SamplerCube s{.texture = &c};
  const auto r = cube1(s, 0, 0, 0);
  // +Z centre: the 2x2 texels (15..16, 15..16) averaged; each has blue 254 and red/green 124 or 131.
  EXPECT_NEAR(r[2], 254.0 / 255.0, 1e-6);
  EXPECT_NEAR(r[0], (124.0 + 131.0) / 2.0 / 255.0, 1e-6);
  EXPECT_TRUE(std::isfinite(r[1]));
}

TEST(NormalizeMethods, MathReferenceNone) {
  tex::SamplerCube s;
  s.method = tex::NormalizeMethod::Math;
  const auto m = cube1(s, 3.0f, 1.5f, 0.9f);
  EXPECT_NEAR(m[0], 0.9319, 1e-4);
  EXPECT_NEAR(m[1], 0.7160, 1e-4);
  EXPECT_NEAR(m[2], 0.6296, 1e-4);
  EXPECT_EQ(m[3], 1.0f);
  // Bit-exact: v * (1 / sqrt(x*x + y*y + z*z)) in float, then 0.5 n + 0.5.
  const float x = 3.0f, y = 1.5f, z = 0.9f;
  const float inv = 1.0f / std::sqrt(x * x + y * y + z * z);
  EXPECT_EQ(m[0], 0.5f * (x * inv) + 0.5f);
  EXPECT_EQ(m[2], 0.5f * (z * inv) + 0.5f);
  s.method = tex::NormalizeMethod::Reference;
  const auto r = cube1(s, 3.0f, 1.5f, 0.9f);
  const double len = std::sqrt(9.0 + 2.25 + double(0.9f) * double(0.9f));
  EXPECT_EQ(r[0], static_cast<float>(0.5 * (3.0 / len) + 0.5));
  EXPECT_EQ(r[2], static_cast<float>(0.5 * (double(0.9f) / len) + 0.5));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r[k], m[k], 2e-7);
  s.method = tex::NormalizeMethod::None;
  const auto u = cube1(s, 2.0f, 0.0f, -4.0f);
  EXPECT_EQ(u[0], 1.5f);
  EXPECT_EQ(u[1], 0.5f);
  EXPECT_EQ(u[2], -1.5f);
  for (auto method : {tex::NormalizeMethod::Math, tex::NormalizeMethod::Reference}) {
    s.method = method;
    const auto z0 = cube1(s, 0, 0, 0);
    EXPECT_EQ(z0[0], 0.5f);
    EXPECT_EQ(z0[1], 0.5f);
    EXPECT_EQ(z0[2], 0.5f);
  }
}

TEST(NormalizeMethods, ProfilerMathVariantsAndRenormalize) {
  tex::SamplerCube s;
  s.method = tex::NormalizeMethod::Math;
  for (auto m : {tex::MathNormalize::Reference, tex::MathNormalize::RsqrtNewton, tex::MathNormalize::Half,
                 tex::MathNormalize::Fixed, tex::MathNormalize::None}) {
    s.math = static_cast<uint8_t>(m);
    const auto r = cube1(s, 3.0f, 1.5f, 0.9f);
    const auto v = tex::normalize_one(m, 3.0f, 1.5f, 0.9f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r[k], 0.5f * v[k] + 0.5f) << tex::to_string(m);
  }
  // math = 0 (Float) is the sampler's own Math path: the same bits as normalize_one(Float).
  s.math = 0;
  const auto r0 = cube1(s, 3.0f, 1.5f, 0.9f);
  const auto v0 = tex::normalize_one(tex::MathNormalize::Float, 3.0f, 1.5f, 0.9f);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r0[k], 0.5f * v0[k] + 0.5f);
  // renormalize: the expanded cube value has unit length and stays near the plain lookup.
  const auto c = tex::make_normalization_cube(32);
  tex::SamplerCube plain{.texture = &c}, renorm{.texture = &c, .renormalize = true};
  const auto p = cube1(plain, 3.0f, 1.5f, 0.9f), q = cube1(renorm, 3.0f, 1.5f, 0.9f);
  double len2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = 2.0 * (q[k] - 0.5);
    len2 += e * e;
    EXPECT_NEAR(q[k], p[k], 0.005);
  }
  EXPECT_NEAR(len2, 1.0, 1e-5);
  EXPECT_EQ(q[3], 1.0f);
}

TEST(CubeSampling, CountersAndBatchesAgree) {
  const auto c = tex::make_normalization_cube(32);
  tex::SamplerCube s{.texture = &c, .unit = 3};
  float x[16], y[16], z[16], out16[64];
  for (int i = 0; i < 16; ++i) {
    x[i] = std::sin(1.7f * i) * 3.0f;
    y[i] = std::cos(0.9f * i + 0.3f);
    z[i] = std::sin(0.4f * i + 2.0f) * 2.0f;
  }
  auto& ctr = cgp::thread_texture_counters();
  const uint64_t calls0 = ctr.calls[3], texels0 = ctr.texels[3];
  tex::sampleCube(s, x, y, z, 16, out16);
  EXPECT_EQ(ctr.calls[3] - calls0, 16u);
  EXPECT_EQ(ctr.texels[3] - texels0, 64u);  // bilinear: 4 texels a lane
  for (int i = 0; i < 16; ++i) {
    const auto r = cube1(s, x[i], y[i], z[i]);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(r[k], out16[k * 16 + i]);
  }
  float outT[64];
  std::thread th([&] { tex::sampleCube(s, x, y, z, 16, outT); });
  th.join();
  for (int i = 0; i < 64; ++i) EXPECT_EQ(outT[i], out16[i]);
}

TEST(Names, CubeEncodingAndMethods) {
  for (auto e : {tex::CubeEncoding::Toolkit, tex::CubeEncoding::Nearest}) {
    tex::CubeEncoding p{};
    ASSERT_TRUE(tex::parse(tex::to_string(e), p));
    EXPECT_EQ(p, e);
  }
  tex::NormalizeMethod m{};
  for (auto name : {"cubemap", "math", "reference", "none"}) {
    ASSERT_TRUE(tex::parse(name, m));
    EXPECT_EQ(tex::to_string(m), name);
  }
  EXPECT_FALSE(tex::parse("normalize", m));
}

}  // namespace

// The Math path runs 16 lanes at a time with a scalar tail: a batch gives every lane the bits a
// one-lane call gives, zero, tiny, huge and NaN vectors included.
TEST(NormalizeMethods, MathBatchEqualsOneLane) {
  tex::SamplerCube s;
  s.method = tex::NormalizeMethod::Math;
  constexpr int n = 37;  // two SIMD batches and a tail of 5
  std::vector<float> x(n), y(n), z(n), out(4 * n);
  uint32_t state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / 16777216.0f * 4.0f - 2.0f;
  };
  for (int i = 0; i < n; ++i) x[i] = next(), y[i] = next(), z[i] = next();
  x[3] = y[3] = z[3] = 0.0f;
  x[7] = 1e-30f, y[7] = -1e-30f;
  x[11] = 3e38f;
  y[19] = std::numeric_limits<float>::quiet_NaN();
  z[33] = -0.0f;
  tex::sampleCube(s, x.data(), y.data(), z.data(), n, out.data());
  for (int i = 0; i < n; ++i) {
    float one[4];
    tex::sampleCube(s, &x[i], &y[i], &z[i], 1, one);
    for (int c = 0; c < 4; ++c) {
      const float a = out[c * n + i], b = one[c];
      EXPECT_TRUE(std::memcmp(&a, &b, sizeof a) == 0) << "lane " << i << " channel " << c << ": " << a << " vs " << b;
    }
  }
}
