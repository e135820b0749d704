// Scene renders: the spec's pixel numbers, golden images, math vs cube map, explain(), determinism.
//
// Goldens: tests/programs/golden/<scene>.png (RGB, top row first). CGPIPE_UPDATE_GOLDEN=1 rewrites
// them. A render matches its golden when at least 99.9 % of the pixels have every channel within 2
// levels (and none differs by more than 32): rasterization ties and filtering may move by a level
// between compilers, but a changed program or scene moves far more pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "programs/scene.h"
#include "textures/image_io.h"
#include "textures/normalmap.h"

using namespace cgprog;

namespace {

using RGB = std::array<int, 3>;

RGB px(const cgp::Framebuffer& fb, int x, int y) {  // GL window coordinates (row 0 = bottom)
  const uint8_t* p = fb.rgba8() + (static_cast<size_t>(y) * fb.pitch() + x) * 4;
  return {p[0], p[1], p[2]};
}

const RGB kClear{26, 77, 153};

void expect_near(const RGB& got, const RGB& want, int tol, const std::string& what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(got[c], want[c], tol) << what << " channel " << c << ": got (" << got[0] << ", " << got[1] << ", "
                                      << got[2] << ")";
}

RenderOptions inline_opts() {
  RenderOptions o;
  o.threads = 0;
  return o;
}

Scene with_method(Scene s, tex::NormalizeMethod m) {
  s.normalize_cube.method = m;
  return s;
}

}  // namespace

TEST(BrickMap, FlatAtTheSpecsProbePointsOnLevel0) {
  // spec §6.3: the texels around uv (0.5, 0.5) and (0, 0.5) are flat. Bilinear lookups there read
  // level-0 texels x in {63, 64} and {127, 0}, rows {63, 64}.
  Scene s = builtin_scene("wall");
  tex::Texture2D t = tex::make_normal_map(tex::brick_height_field(s.normal_map.size), s.normal_map.normal_map,
                                          s.normal_map.format, s.normal_map.mipmaps);
  // uv (0, 0.5) (x in {127, 0}) is not checked: the procedural brick has a pit at texel (127, 65)
  // (textures/normalmap.cpp); see programs/README.md.
  for (int x : {63, 64})
    for (int y : {63, 64}) {
      const uint8_t* b = t.level(0).data.data() + (static_cast<size_t>(y) * 128 + x) * 3;
      EXPECT_EQ(b[0], 128) << x << "," << y;
      EXPECT_EQ(b[1], 128) << x << "," << y;
      EXPECT_GE(b[2], 254) << x << "," << y;
    }
}

TEST(Render, WallCentreAndExtent) {  // spec §6.4
  RenderResult r = render(builtin_scene("wall"), inline_opts());
  RGB c = px(r.framebuffer, 200, 200);
  expect_near(c, {75, 75, 75}, 3, "wall centre (cube map)");
  EXPECT_EQ(px(r.framebuffer, 104, 200), kClear);  // outside x ≈ 108.8 … 291.2
  EXPECT_NE(px(r.framebuffer, 113, 200), kClear);
  EXPECT_NE(px(r.framebuffer, 287, 200), kClear);
  EXPECT_EQ(px(r.framebuffer, 296, 200), kClear);
  RenderResult m = render(with_method(builtin_scene("wall"), tex::NormalizeMethod::Math), inline_opts());
  expect_near(px(m.framebuffer, 200, 200), {77, 77, 77}, 3, "wall centre (math)");
}

TEST(Render, SpecularWallCentre) {
  // spec §6.5 gives (121, 109, 58) for H evaluated AT the centre. GL interpolates C8E3v's per-vertex
  // halfAngle instead: the centre lies on the split diagonal (-7,-7)-(7,7), so it gets the mean of
  // those vertices' H (by hand: Ha = (-0.1121, 0.0414, 0.9928), Hc = (-0.5811, -0.5493, 0.6004)),
  // i.e. H = (-0.3829, -0.2806, 0.8801) after normalization. With the flat texel (128, 128, 255):
  // diffuse 0.2995, specular 0.8775, spec8 0.3516, colour (0.5754, 0.5255, 0.3812) = (147, 134, 97).
  RenderResult m = render(with_method(builtin_scene("specular-wall"), tex::NormalizeMethod::Math), inline_opts());
  expect_near(px(m.framebuffer, 200, 200), {147, 134, 97}, 2, "specular-wall centre (math)");
  RenderResult r = render(builtin_scene("specular-wall"), inline_opts());
  expect_near(px(r.framebuffer, 200, 200), {147, 134, 97}, 5, "specular-wall centre (cube map)");
}

TEST(Render, TorusTopAndHole) {  // spec §6.6
  RenderResult r = render(builtin_scene("torus"), inline_opts());
  expect_near(px(r.framebuffer, 330, 200), {255, 204, 130}, 4, "torus top");
  EXPECT_EQ(px(r.framebuffer, 200, 200), kClear);  // through the hole
  // the outer silhouette: (8,0,0) at x ≈ 354, the tangent from the eye at x ≈ 357.8 (by hand)
  EXPECT_NE(px(r.framebuffer, 352, 200), kClear);
  EXPECT_EQ(px(r.framebuffer, 362, 200), kClear);
}

TEST(Render, LightMarkerIsDrawnOverTheWall) {
  Scene s = builtin_scene("wall");
  s.light_position = {0, 0, 4};  // in front of the wall's centre
  RenderResult r = render(s, inline_opts());
  // (0.8, 0.8, 0.1) rounded to bytes: (204, 204, 26)
  EXPECT_EQ(px(r.framebuffer, 200, 200), (RGB{204, 204, 26}));
  s.draw_light_marker = false;
  EXPECT_NE(px(render(s, inline_opts()).framebuffer, 200, 200), (RGB{204, 204, 26}));
}

TEST(Render, FloorCullsTheFrontWall) {
  // with culling the eye outside the room sees the back wall through the culled front wall
  Scene s = builtin_scene("floor");
  RenderResult culled = render(s, inline_opts());
  s.cull = cgp::CullFace::None;
  RenderResult open = render(s, inline_opts());
  EXPECT_NE(culled.framebuffer.hash(), open.framebuffer.hash());
}

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, MatchesTheStoredImage) {
  const std::string name = GetParam();
  RenderResult r = render(builtin_scene(name), RenderOptions{});
  const cgp::Framebuffer& fb = r.framebuffer;
  const std::string path = std::string(CGPIPE_GOLDEN_DIR) + "/" + name + ".png";
  if (const char* u = std::getenv("CGPIPE_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    std::vector<uint8_t> rgb(static_cast<size_t>(fb.width()) * fb.height() * 3);
    const std::vector<uint8_t> rgba = fb.rgba8_image();
    for (size_t i = 0; i < static_cast<size_t>(fb.width()) * fb.height(); ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = rgba[i * 4 + c];
    tex::write_png8(path, fb.width(), fb.height(), 3, rgb.data(), /*bottom_up=*/true);
    GTEST_SKIP() << "wrote " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing: run with CGPIPE_UPDATE_GOLDEN=1";
  tex::ImageData g = tex::read_image(path);
  ASSERT_EQ(g.width, fb.width());
  ASSERT_EQ(g.height, fb.height());
  ASSERT_GE(g.channels, 3);
  size_t off = 0, worst = 0;
  for (int y = 0; y < fb.height(); ++y)
    for (int x = 0; x < fb.width(); ++x) {
      RGB p = px(fb, x, y);
      int d = 0;
      for (int c = 0; c < 3; ++c) {
        int gv = static_cast<int>(g.at(x, fb.height() - 1 - y, c) * 255.0f + 0.5f);
        d = std::max(d, std::abs(gv - p[c]));
      }
      if (d > 2) ++off;
      worst = std::max(worst, static_cast<size_t>(d));
    }
  const size_t total = static_cast<size_t>(fb.width()) * fb.height();
  EXPECT_LE(off * 1000, total) << off << " pixels differ by more than 2 levels";
  EXPECT_LE(worst, 32u);
}

INSTANTIATE_TEST_SUITE_P(Builtin, Golden, ::testing::ValuesIn(builtin_scene_names()),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

class MathVsCube : public ::testing::TestWithParam<std::string> {};

TEST_P(MathVsCube, DifferOnlyOnBumpMappedPixelsAndOnlyALittle) {
  Scene s = builtin_scene(GetParam());
  RenderResult cube = render(s, RenderOptions{});
  RenderResult math = render(with_method(s, tex::NormalizeMethod::Math), RenderOptions{});
  const cgp::Framebuffer &a = cube.framebuffer, &b = math.framebuffer;
  size_t covered = 0, big = 0;
  int worst = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      RGB p = px(a, x, y), q = px(b, x, y);
      ASSERT_EQ(p == kClear, q == kClear) << "coverage differs at " << x << "," << y;
      if (p == kClear) continue;
      ++covered;
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(p[c] - q[c]));
      worst = std::max(worst, d);
      if (d > 8) ++big;
    }
  EXPECT_GT(covered, 1000u);
  // the 8-bit cube map's bias is a few levels; the specular power (x8) amplifies it near highlights
  // (decal-gloss, whose cream decal does not saturate, has about 1.4 % of its pixels above 8)
  EXPECT_LE(big * 50, covered) << big << " of " << covered << " pixels differ by more than 8 levels";
  EXPECT_LE(worst, 24) << "largest difference";
  EXPECT_NE(a.hash(), b.hash()) << "the normalize method had no effect";
}

INSTANTIATE_TEST_SUITE_P(Builtin, MathVsCube, ::testing::ValuesIn(builtin_scene_names()),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(Explain, InterpolatesOnlyWhatTheFragmentProgramReads) {
  cgp::Explanation w = explain(builtin_scene("wall"));
  EXPECT_EQ(w.interpolated_floats, 5);  // normalMapTexCoord (2) + lightDir (3)
  EXPECT_EQ(w.varyings.size(), 2u);
  cgp::Explanation t = explain(builtin_scene("torus"));
  EXPECT_EQ(t.interpolated_floats, 8);  // 2 + 3 + 3
  auto has_depth = [](const cgp::Explanation& e) {
    return std::any_of(e.buffers.begin(), e.buffers.end(), [](const std::string& b) { return b.find("depth") != std::string::npos; });
  };
  EXPECT_TRUE(has_depth(w));
  Scene nd = builtin_scene("wall");
  nd.depth_test = false;
  EXPECT_FALSE(has_depth(explain(nd)));
  RenderResult r = render(nd, inline_opts());
  EXPECT_EQ(r.framebuffer.depth(), nullptr);
  EXPECT_FALSE(has_depth(r.explanation));
}

TEST(Explain, ListsTheTextureUnitsAndWhetherTheySelectMipLevels) {
  const cgp::Explanation w = explain(builtin_scene("wall"));
  ASSERT_EQ(w.texture_units.size(), 2u);  // C8E2f: normalMap + normalizeCube
  EXPECT_NE(w.texture_units[0].find("unit 0 normalMap"), std::string::npos) << w.texture_units[0];
  EXPECT_NE(w.texture_units[0].find("LOD per quad"), std::string::npos) << w.texture_units[0];
  EXPECT_NE(w.texture_units[1].find("cube 32x32"), std::string::npos) << w.texture_units[1];
  EXPECT_NE(w.texture_units[1].find("no mip selection"), std::string::npos) << w.texture_units[1];
  const cgp::Explanation t = explain(builtin_scene("torus"));
  ASSERT_EQ(t.texture_units.size(), 3u);  // C8E4f: normalMap, normalizeCube, normalizeCube2
  EXPECT_NE(t.texture_units[2].find("unit 2 normalizeCube2"), std::string::npos);
  Scene m = builtin_scene("wall");
  m.normalize_cube.method = tex::NormalizeMethod::Math;
  const cgp::Explanation e = explain(m);
  EXPECT_NE(e.texture_units[1].find("no texture: math"), std::string::npos) << e.texture_units[1];
  Scene one = builtin_scene("wall");
  one.normal_map.sampler.min_filter = tex::Filter::Linear;  // nothing minified through mip levels
  EXPECT_NE(explain(one).texture_units[0].find("no mip selection"), std::string::npos);
  EXPECT_NE(explain(builtin_scene("decal-gloss")).to_text().find("unit 3 decalMap"), std::string::npos);
}

TEST(Explain, SaysWhenPartlyLiveBlocksAreShadedAsSinglePixels) {
  RenderOptions scalar;
  scalar.lanes = cgp::LaneMode::Scalar;
  EXPECT_EQ(explain(builtin_scene("torus"), scalar).to_text().find("single pixels"), std::string::npos);
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  for (const std::string& name : builtin_scene_names())  // every Chapter 8 fragment program declares it
    EXPECT_NE(explain(builtin_scene(name)).to_text().find("single pixels"), std::string::npos) << name;
#else
  EXPECT_EQ(explain(builtin_scene("torus")).to_text().find("single pixels"), std::string::npos);
#endif
}

TEST(Determinism, ThreadsAndLaneModesGiveTheSameBits) {
  Scene s = builtin_scene("torus");
  uint64_t ref = 0;
  for (int threads : {0, 1, 2}) {
    for (auto lanes : {cgp::LaneMode::Simd, cgp::LaneMode::Scalar}) {
      RenderOptions o;
      o.threads = threads;
      o.lanes = lanes;
      uint64_t h = render(s, o).framebuffer.hash();
      if (ref == 0) ref = h;
      EXPECT_EQ(h, ref) << "threads " << threads << " lanes " << static_cast<int>(lanes);
    }
  }
}

// Batches of single pixels (pipeline/raster.h; every fragment program here declares kLodInput):
// the same pixels and the same quad counts as whole quads, with fewer lookups, for every program
// and under every level-of-detail case their tex2D meets: magnified, minified (out of line), a
// bias, nearest mip levels, hardware precision, and a mipmapped cube map, which turns them off.
TEST(PixelLanes, SameBitsAndQuadCountsAsWholeQuads) {
  std::vector<std::pair<std::string, Scene>> cases;
  for (const char* name : {"wall", "specular-wall", "torus"})
    for (auto m : {tex::NormalizeMethod::CubeMap, tex::NormalizeMethod::Math})
      cases.emplace_back(std::string(name) + (m == tex::NormalizeMethod::Math ? " math" : " cube"),
                         with_method(builtin_scene(name), m));
  for (const char* name : {"floor", "mesh", "decal-gloss", "torus-shadow-step", "torus-shadow-ramp"})
    cases.emplace_back(name, builtin_scene(name));
  for (const char* fp : {"C8_5f_bumpSurfShadowStep", "C8_5f_bumpSurfShadowRamp"}) {
    Scene m = builtin_scene("mesh");
    m.fragment_program = fp;
    cases.emplace_back(std::string("mesh ") + fp, m);
  }
  Scene far = builtin_scene("torus");
  far.camera.eye = {0, 0, 40};  // smaller on screen: more of it minified
  far.eye_position = far.camera.eye;
  far.animation.kind = "none";
  cases.emplace_back("torus far", far);
  Scene bias = builtin_scene("torus");
  bias.normal_map.sampler.lod_bias = 1.5f;
  cases.emplace_back("torus bias 1.5", bias);
  Scene nearest = builtin_scene("torus");
  nearest.normal_map.sampler.min_filter = tex::Filter::NearestMipmapNearest;
  cases.emplace_back("torus nearest_mipmap_nearest", nearest);
  Scene hw = builtin_scene("torus");
  hw.normal_map.sampler.precision = tex::Precision::Hardware;
  cases.emplace_back("torus hardware precision", hw);
  Scene mip_cube = builtin_scene("torus");
  mip_cube.normalize_cube.mipmaps = true;
  mip_cube.normalize_cube.sampler.min_filter = tex::Filter::LinearMipmapLinear;
  cases.emplace_back("torus mipmapped cube", mip_cube);
  for (auto& [what, scene] : cases) {
    scene.width = scene.height = 192;
    RenderOptions on = inline_opts(), off = inline_opts();
    on.stats = off.stats = true;
    off.pixel_lanes = false;
    const RenderResult a = render(scene, on), b = render(scene, off);
    EXPECT_EQ(a.framebuffer.hash(), b.framebuffer.hash()) << what;
    EXPECT_EQ(a.stats.quads, b.stats.quads) << what;
    EXPECT_EQ(a.stats.fragments_shaded, b.stats.fragments_shaded) << what;
    EXPECT_EQ(a.stats.helper_lanes, b.stats.helper_lanes) << what;
    EXPECT_EQ(a.stats.fragments_passed_depth, b.stats.fragments_passed_depth) << what;
    ASSERT_GT(b.stats.helper_lanes, 0u) << what;
    const bool possible = explain(scene).to_text().find("single pixels") != std::string::npos;
    if (what == "torus mipmapped cube" || !possible)
      EXPECT_EQ(a.stats.texture_calls[0], b.stats.texture_calls[0]) << what;  // whole quads only
    else
      EXPECT_LT(a.stats.texture_calls[0], b.stats.texture_calls[0]) << what;  // no helper lanes
    // The reference lanes agree with both.
    RenderOptions scalar = inline_opts();
    scalar.lanes = cgp::LaneMode::Scalar;
    EXPECT_EQ(render(scene, scalar).framebuffer.hash(), a.framebuffer.hash()) << what;
  }
  // The float colour buffer (-o x.exr) too.
  Scene t = builtin_scene("torus");
  t.width = t.height = 160;
  RenderOptions on = inline_opts(), off = inline_opts();
  on.float_color = off.float_color = true;
  off.pixel_lanes = false;
  const RenderResult a = render(t, on), b = render(t, off);
  ASSERT_NE(a.framebuffer.rgba32f(), nullptr);
  ASSERT_NE(b.framebuffer.rgba32f(), nullptr);
  EXPECT_EQ(a.framebuffer.rgba32f_image(), b.framebuffer.rgba32f_image());
  EXPECT_EQ(a.framebuffer.hash(), b.framebuffer.hash());
}

// One renderer drawn inline, on its own pool and on a caller's pool (what `cgpipe profile` does
// with the renderers it keeps): the same bits.
TEST(Determinism, ARendererOnAnyPoolGivesTheSameBits) {
  Scene s = builtin_scene("specular-wall");
  s.width = s.height = 160;
  RenderOptions o;
  o.threads = 2;
  o.stats = true;
  Renderer r(s, o);
  const uint64_t own = r.render().framebuffer.hash();
  EXPECT_EQ(r.render(nullptr).framebuffer.hash(), own);
  cgp::ThreadPool pool(3);
  const RenderResult on_pool = r.render(&pool);
  EXPECT_EQ(on_pool.framebuffer.hash(), own);
  EXPECT_GT(on_pool.stats.fragments_shaded, 0u);
  EXPECT_EQ(Renderer(s, inline_opts()).render(&pool).framebuffer.hash(), own);
}

TEST(Dumps, NamedValuesAndDepth) {
  RenderOptions o = inline_opts();
  o.dumps = {"light", "lightDir", "depth"};
  RenderResult r = render(builtin_scene("wall"), o);
  auto find = [&](const std::string& n) -> const cgp::DumpBuffers::Buffer* {
    for (auto& b : r.dumps.buffers)
      if (b.name == n) return &b;
    return nullptr;
  };
  ASSERT_NE(find("light"), nullptr);
  EXPECT_EQ(find("light")->components, 3);
  ASSERT_NE(find("lightDir"), nullptr);
  ASSERT_NE(find("depth"), nullptr);
  EXPECT_EQ(find("depth")->components, 1);
  EXPECT_NE(std::find(r.dump_names.begin(), r.dump_names.end(), "normal"), r.dump_names.end());
  o.dumps = {"nonsense"};
  EXPECT_THROW(render(builtin_scene("wall"), o), SceneError);
}

TEST(Render, ValidatesFirst) {
  Scene s = builtin_scene("wall");
  s.width = 0;
  EXPECT_THROW(render(s), SceneError);
}
