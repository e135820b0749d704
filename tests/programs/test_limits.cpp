// programs/limits.h: the memory estimate of a run and --max-memory sizes.
#include <gtest/gtest.h>

#include <string>

#include "programs/limits.h"
#include "programs/scene.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"

namespace {

using cgprog::estimate_memory;
using cgprog::MemoryEstimate;

uint64_t item(const MemoryEstimate& e, const std::string& what) {
  for (const auto& i : e.items)
    if (i.what == what) return i.bytes;
  return 0;
}

constexpr uint64_t kMiB = uint64_t(1) << 20, kGiB = uint64_t(1) << 30;

TEST(MemoryEstimate, FramebufferPlanesScaleWithPixels) {
  cgprog::Scene s = cgprog::builtin_scene("wall");
  s.width = 1000;
  s.height = 500;
  cgprog::RenderOptions opts;
  MemoryEstimate e = estimate_memory(s, opts, false, false);
  EXPECT_EQ(item(e, "colour buffer"), 1000u * 500 * 4);
  EXPECT_EQ(item(e, "depth buffer"), s.depth_test ? 1000u * 500 * 4 : 0u);
  EXPECT_EQ(item(e, "float colour buffer"), 0u);
  EXPECT_EQ(item(e, "PNG encoding"), 0u);
  opts.float_color = true;
  opts.dumps = {"depth", "lightDir"};
  e = estimate_memory(s, opts, true, true);
  EXPECT_EQ(item(e, "float colour buffer"), 1000u * 500 * 16);
  EXPECT_EQ(item(e, "dump 'depth'"), 1000u * 500 * 4);
  EXPECT_EQ(item(e, "dump 'lightDir'"), 1000u * 500 * 16);
  EXPECT_EQ(item(e, "EXR encoding"), 1000u * 500 * 32);
  EXPECT_GT(item(e, "dump file encoding"), 2 * 1000u * 500 * 20);
  EXPECT_GT(item(e, "normalMap texture"), 128u * 128 * 3);  // the 128² brick with its mips
  EXPECT_GT(item(e, "normalization cube"), 6u * 32 * 32 * 3 - 1);
  EXPECT_GT(item(e, "mesh"), 0u);
  uint64_t sum = 0;
  for (const auto& i : e.items) sum += i.bytes;
  EXPECT_EQ(e.total(), sum);
}

/// The bytes a texture holds: its levels, and the samplers' packed texels and decoded planes.
uint64_t held_bytes(const tex::Texture2D& t) {
  uint64_t n = t.packed().size() * sizeof(uint32_t) + t.unorm_planes().size() * sizeof(float);
  for (int l = 0; l < t.levels(); ++l) n += t.level(l).data.size();
  return n;
}

// The estimate covers what the built textures hold, the samplers' copies included (the decoded
// planes are three times the texels' bytes of an RGB8 map).
TEST(MemoryEstimate, TexturesAtLeastWhatTheyHold) {
  const cgprog::Scene s = cgprog::builtin_scene("torus");
  const MemoryEstimate e = estimate_memory(s, {}, false, false);
  const cgprog::Texture2DSpec& nm = s.normal_map;
  ASSERT_EQ(nm.source, "brick");
  const tex::Texture2D map = tex::make_normal_map(tex::brick_height_field(nm.size), nm.normal_map, nm.format, nm.mipmaps);
  EXPECT_FALSE(map.unorm_planes().empty());
  EXPECT_GE(item(e, "normalMap texture"), held_bytes(map));
  const cgprog::CubeSpec& c = s.normalize_cube;
  const tex::TextureCube cube = tex::make_normalization_cube(c.size, c.format, c.encoding, c.mipmaps);
  uint64_t cube_bytes = cube.packed().size() * sizeof(uint32_t) + cube.unorm_planes().size() * sizeof(float);
  for (int f = 0; f < 6; ++f) cube_bytes += held_bytes(cube.face(f));
  EXPECT_FALSE(cube.unorm_planes().empty());
  EXPECT_GE(item(e, "normalization cube"), cube_bytes);
}

TEST(MemoryEstimate, LargestFramebufferIsRefusedUnderALimit) {
  cgprog::Scene s = cgprog::builtin_scene("wall");
  s.width = s.height = 16384;
  const MemoryEstimate e = estimate_memory(s, {}, true, false);
  EXPECT_GT(e.total(), 3 * kGiB);  // colour 1 GiB, depth 1 GiB, PNG encoding 2 GiB
  EXPECT_NO_THROW(cgprog::check_memory(e, 0));  // 0: no limit
  EXPECT_NO_THROW(cgprog::check_memory(e, e.total()));
  try {
    cgprog::check_memory(e, kGiB);
    FAIL() << "no error";
  } catch (const cgprog::SceneError& x) {
    const std::string m = x.what();
    EXPECT_NE(m.find("needs about 4.0 GiB: PNG encoding 2.0 GiB, colour buffer 1.0 GiB, depth buffer 1.0 GiB"),
              std::string::npos) << m;
    EXPECT_NE(m.find("more than the memory limit of 1.0 GiB (--max-memory"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(MemoryEstimate, GeometryAndTexturesCount) {
  cgprog::Scene s = cgprog::builtin_scene("torus");
  const uint64_t small = item(estimate_memory(s, {}, false, false), "mesh");
  s.geometry.rings = s.geometry.sides = 4096;
  const uint64_t big = item(estimate_memory(s, {}, false, false), "mesh");
  EXPECT_GT(big, 1000 * small);
  EXPECT_GT(big, 4 * kGiB);  // 33.6 M vertices
  s.normal_map.size = 16384;
  EXPECT_GT(item(estimate_memory(s, {}, false, false), "normalMap texture"), 8 * kGiB);
  s.normalize_cube.method = tex::NormalizeMethod::Math;  // no cube map then
  EXPECT_EQ(item(estimate_memory(s, {}, false, false), "normalization cube"), 0u);
}

TEST(MemoryEstimate, ImageTexturesAreSizedFromTheirHeader) {
  cgprog::Scene s = cgprog::builtin_scene("wall");
  s.normal_map.source = "normal-image";
  s.normal_map.path = std::string(CGPIPE_TEST_DATA) + "/bad-files/png_ok_16x16.png";
  const uint64_t b = item(estimate_memory(s, {}, false, false), "normalMap texture");
  EXPECT_GT(b, 16u * 16 * 3);
  EXPECT_LT(b, 64u * 1024);
  // A header claiming 100000 x 100000 is refused from the header, by the texture size limit.
  s.normal_map.path = std::string(CGPIPE_TEST_DATA) + "/bad-files/png_header_100000x100000.png";
  EXPECT_THROW(estimate_memory(s, {}, false, false), tex::Error);
}

TEST(ByteSize, ParsesUnitsAndRejectsJunk) {
  uint64_t b = 0;
  ASSERT_TRUE(cgprog::parse_byte_size("8G", b));
  EXPECT_EQ(b, 8 * kGiB);
  ASSERT_TRUE(cgprog::parse_byte_size("512m", b));
  EXPECT_EQ(b, 512 * kMiB);
  ASSERT_TRUE(cgprog::parse_byte_size("1.5GiB", b));
  EXPECT_EQ(b, 3 * kGiB / 2);
  ASSERT_TRUE(cgprog::parse_byte_size("100000", b));
  EXPECT_EQ(b, 100000u);
  ASSERT_TRUE(cgprog::parse_byte_size("2KB", b));
  EXPECT_EQ(b, 2048u);
  ASSERT_TRUE(cgprog::parse_byte_size("0", b));
  EXPECT_EQ(b, 0u);
  for (const char* bad : {"", "G", "lots", "-1G", "1X", "1GG", "nan", "inf", "1e30", "8 G"}) {
    SCOPED_TRACE(bad);
    EXPECT_FALSE(cgprog::parse_byte_size(bad, b));
  }
  EXPECT_EQ(cgprog::format_bytes(512), "512 B");
  EXPECT_EQ(cgprog::format_bytes(3 * kGiB / 2), "1.5 GiB");
  const uint64_t d = cgprog::default_memory_limit();
  EXPECT_GT(d, 0u);
  EXPECT_LE(d, 8 * kGiB);
}

}  // namespace
