// In-process tests of programs/scene_json and programs/output: round trips of every built-in
// scene, every field, and the one-line positioned error messages.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "programs/output.h"
#include "programs/scene.h"
#include "programs/scene_json.h"

namespace {

using cgprog::Scene;
using cgprog::SceneError;

std::string error_of(const std::string& text, const std::string& file = "scene.json") {
  try {
    cgprog::scene_from_json(text, file);
  } catch (const SceneError& e) {
    std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << "error must be one line: " << what;
    return what;
  }
  ADD_FAILURE() << "no error for: " << text;
  return {};
}

void expect_same_sampler(const tex::SamplerState& a, const tex::SamplerState& b) {
  EXPECT_EQ(a.min_filter, b.min_filter);
  EXPECT_EQ(a.mag_filter, b.mag_filter);
  EXPECT_EQ(a.wrap_s, b.wrap_s);
  EXPECT_EQ(a.wrap_t, b.wrap_t);
  EXPECT_EQ(a.precision, b.precision);
  EXPECT_EQ(a.seamless, b.seamless);
  EXPECT_EQ(a.srgb, b.srgb);
  EXPECT_EQ(a.lod_bias, b.lod_bias);
}
void expect_same_texture(const cgprog::Texture2DSpec& a, const cgprog::Texture2DSpec& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.size, b.size);
  EXPECT_EQ(a.normal_map.kernel, b.normal_map.kernel);
  EXPECT_EQ(a.normal_map.scale, b.normal_map.scale);
  EXPECT_EQ(a.normal_map.border, b.normal_map.border);
  EXPECT_EQ(a.normal_map.green, b.normal_map.green);
  EXPECT_EQ(a.channel, b.channel);
  EXPECT_EQ(a.format, b.format);
  EXPECT_EQ(a.mipmaps, b.mipmaps);
  expect_same_sampler(a.sampler, b.sampler);
}
/// Field by field: every member of Scene (update with scene.h).
void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.vertex_program, b.vertex_program);
  EXPECT_EQ(a.fragment_program, b.fragment_program);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.clear_color, b.clear_color);
  EXPECT_EQ(a.depth_test, b.depth_test);
  EXPECT_EQ(a.cull, b.cull);
  EXPECT_EQ(a.camera.eye, b.camera.eye);
  EXPECT_EQ(a.camera.center, b.camera.center);
  EXPECT_EQ(a.camera.up, b.camera.up);
  EXPECT_EQ(a.camera.fovy_degrees, b.camera.fovy_degrees);
  EXPECT_EQ(a.camera.aspect, b.camera.aspect);
  EXPECT_EQ(a.camera.z_near, b.camera.z_near);
  EXPECT_EQ(a.camera.z_far, b.camera.z_far);
  EXPECT_EQ(a.geometry.shape, b.geometry.shape);
  EXPECT_EQ(a.geometry.obj_path, b.geometry.obj_path);
  EXPECT_EQ(a.geometry.rings, b.geometry.rings);
  EXPECT_EQ(a.geometry.sides, b.geometry.sides);
  EXPECT_EQ(a.geometry.ring_radius, b.geometry.ring_radius);
  EXPECT_EQ(a.geometry.tube_radius, b.geometry.tube_radius);
  EXPECT_EQ(a.light_position, b.light_position);
  EXPECT_EQ(a.light_angle, b.light_angle);
  EXPECT_EQ(a.eye_position, b.eye_position);
  EXPECT_EQ(a.ambient, b.ambient);
  EXPECT_EQ(a.LMd, b.LMd);
  EXPECT_EQ(a.LMs, b.LMs);
  expect_same_texture(a.normal_map, b.normal_map);
  ASSERT_EQ(a.decal.has_value(), b.decal.has_value());
  if (a.decal) expect_same_texture(*a.decal, *b.decal);
  EXPECT_EQ(a.normalize_cube.size, b.normalize_cube.size);
  EXPECT_EQ(a.normalize_cube.format, b.normalize_cube.format);
  EXPECT_EQ(a.normalize_cube.encoding, b.normalize_cube.encoding);
  EXPECT_EQ(a.normalize_cube.mipmaps, b.normalize_cube.mipmaps);
  EXPECT_EQ(a.normalize_cube.method, b.normalize_cube.method);
  EXPECT_EQ(a.normalize_cube.math, b.normalize_cube.math);
  EXPECT_EQ(a.normalize_cube.renormalize, b.normalize_cube.renormalize);
  expect_same_sampler(a.normalize_cube.sampler, b.normalize_cube.sampler);
  EXPECT_EQ(a.animation.kind, b.animation.kind);
  EXPECT_EQ(a.animation.frame, b.animation.frame);
  EXPECT_EQ(a.draw_light_marker, b.draw_light_marker);
}

TEST(CliSceneJson, RoundTripEveryBuiltin) {
  for (const auto& name : cgprog::builtin_scene_names()) {
    SCOPED_TRACE(name);
    const Scene s = cgprog::builtin_scene(name);
    const std::string text = cgprog::to_json(s).dump(2);
    const Scene back = cgprog::scene_from_json(text, name + ".json");
    expect_same_scene(s, back);
    EXPECT_EQ(cgprog::to_json(back).dump(2), text);
  }
}

TEST(CliSceneJson, RoundTripEveryFieldChanged) {
  Scene s;
  s.name = "every-field";
  s.description = "all \"fields\" changed\n(with escapes) \xC3\xA9";
  s.vertex_program = "C8E6v_torus";
  s.fragment_program = "C8_5f_decalGloss";
  s.width = 123;
  s.height = 77;
  s.clear_color = {0.25f, 0.1f, 1.0f / 3.0f, 1.0f};
  s.depth_test = false;
  s.cull = cgp::CullFace::FrontAndBack;
  s.camera = {{1.5f, -2, 3}, {0.1f, 0.2f, 0.3f}, {0, 0, 1}, 33.3f, 1.7777778f, 0.01f, 1e4f};
  s.geometry = {"obj", "/data/bunny.obj", 7, 9, 3.25f, 0.125f};
  s.light_position = {1e-7f, -3.4e38f, 7};
  s.light_angle = -1.0f;
  s.eye_position = {4, 5, 6};
  s.ambient = 0.123456789f;
  s.LMd = {0.1f, 0.2f, 0.3f, 0.4f};
  s.LMs = {0.5f, 0.6f, 0.7f, 0.8f};
  s.normal_map.source = "height-image";
  s.normal_map.path = "/data/h.png";
  s.normal_map.size = 64;
  s.normal_map.normal_map = {tex::Kernel::Scharr, 4.5f, tex::Border::Clamp, tex::Green::Down};
  s.normal_map.channel = 2;
  s.normal_map.format = tex::Format::RGB16;
  s.normal_map.mipmaps = false;
  s.normal_map.sampler = {tex::Filter::NearestMipmapNearest, tex::Filter::Nearest, tex::Wrap::MirroredRepeat,
                          tex::Wrap::ClampToEdge, tex::Precision::Hardware, true, true, -0.5f};
  cgprog::Texture2DSpec d;
  d.source = "decal-checker";
  d.size = 32;
  d.format = tex::Format::RGBA8;
  s.decal = d;
  s.normalize_cube.size = 8;
  s.normalize_cube.format = tex::Format::RGB32F;
  s.normalize_cube.encoding = tex::CubeEncoding::Nearest;
  s.normalize_cube.mipmaps = true;
  s.normalize_cube.method = tex::NormalizeMethod::Math;
  s.normalize_cube.math = static_cast<uint8_t>(tex::MathNormalize::Half);
  s.normalize_cube.renormalize = true;
  s.normalize_cube.sampler.seamless = true;
  s.animation = {"eye-orbit", 42};
  s.draw_light_marker = false;
  const std::string text = cgprog::to_json(s).dump();
  expect_same_scene(s, cgprog::scene_from_json(text, "x.json"));
}

TEST(CliSceneJson, FloatsPrintShortest) {
  Scene s;
  s.ambient = 0.1f;
  EXPECT_EQ(cgprog::to_json(s)["ambient"].dump(), "0.1");
}

TEST(CliSceneJson, MissingKeysTakeTheBase) {
  const Scene torus = cgprog::builtin_scene("torus");
  Scene s = cgprog::scene_from_json(R"({"base": "torus", "width": 200})", "t.json");
  EXPECT_EQ(s.width, 200);
  EXPECT_EQ(s.height, torus.height);
  EXPECT_EQ(s.name, torus.name);
  EXPECT_EQ(s.vertex_program, torus.vertex_program);
  EXPECT_EQ(s.LMd, torus.LMd);
  // A nested object changes only the keys it names.
  s = cgprog::scene_from_json(R"({"base": "torus", "camera": {"fovy": 45}})", "t.json");
  EXPECT_EQ(s.camera.fovy_degrees, 45.0f);
  EXPECT_EQ(s.camera.eye, torus.camera.eye);
  // Without a base: Scene{}, named after the file.
  s = cgprog::scene_from_json("{}", "dir/my-scene.json");
  EXPECT_EQ(s.name, "my-scene");
  EXPECT_EQ(s.vertex_program, Scene{}.vertex_program);
  // decal: null removes the base's decal; an object starts from Texture2DSpec{}.
  s = cgprog::scene_from_json(R"({"base": "decal-gloss", "decal": null})", "d.json");
  EXPECT_FALSE(s.decal.has_value());
  s = cgprog::scene_from_json(R"({"decal": {"size": 16}})", "d.json");
  ASSERT_TRUE(s.decal.has_value());
  EXPECT_EQ(s.decal->size, 16);
  EXPECT_EQ(s.decal->source, cgprog::Texture2DSpec{}.source);
}

TEST(CliSceneJson, CommentsAndLenientEnumNames) {
  Scene s = cgprog::scene_from_json("// c\n{ /* c */ \"cull\": \"FRONT-AND-BACK\",\n"
                                    " \"normalMap\": {\"sampler\": {\"wrapS\": \"clamp-to-edge\"}} }",
                                    "c.json");
  EXPECT_EQ(s.cull, cgp::CullFace::FrontAndBack);
  EXPECT_EQ(s.normal_map.sampler.wrap_s, tex::Wrap::ClampToEdge);
}

TEST(CliSceneJson, UnknownKeyNamesKeyLineAndValidKeys) {
  std::string e = error_of("{\n  \"base\": \"wall\",\n\n  \"lightPositon\": [1, 2, 3]\n}");
  EXPECT_NE(e.find("scene.json:4: unknown key 'lightPositon' in 'scene'; valid keys: "), std::string::npos) << e;
  EXPECT_NE(e.find("lightPosition"), std::string::npos) << e;
  e = error_of("{\"normalMap\": {\n \"sampler\": {\n  \"wrap\": \"repeat\"}}}");
  EXPECT_NE(e.find("scene.json:3: unknown key 'wrap' in 'normalMap.sampler'"), std::string::npos) << e;
  // The same key text elsewhere does not confuse the line: positions follow the structure.
  e = error_of("{\"description\": \"fov\",\n \"camera\": {\n \"zNear\": 1,\n \"fov\": 3}}");
  EXPECT_NE(e.find("scene.json:4: unknown key 'fov' in 'camera'"), std::string::npos) << e;
}

TEST(CliSceneJson, InvalidJsonHasLineAndColumn) {
  std::string e = error_of("{\n  \"width\": 400,\n  \"height\": ]\n}");
  EXPECT_NE(e.find("scene.json:3:13: invalid JSON"), std::string::npos) << e;
  e = error_of("");
  EXPECT_NE(e.find("scene.json:1:1: invalid JSON"), std::string::npos) << e;
}

TEST(CliSceneJson, NulBytesAreRefusedByPosition) {
  // nlohmann's lexer takes a NUL as the end of input: "{}\0garbage" would otherwise be read as "{}".
  std::string e = error_of(std::string("{\n  \"width\": 64\0, \"x\": 1}", 21));
  EXPECT_NE(e.find("scene.json:2:14: invalid JSON: a NUL byte"), std::string::npos) << e;
  e = error_of(std::string("{}\0", 3));
  EXPECT_NE(e.find("scene.json:1:3: invalid JSON: a NUL byte"), std::string::npos) << e;
}

TEST(CliSceneJson, LineCommentsEndAtCarriageReturn) {
  // As in nlohmann's lexer, a // comment ends at CR as well as LF (old Mac line ends). The key
  // positions must follow the same rule: this input once made the position index loop forever
  // (found by fuzz_scene_json).
  Scene s = cgprog::scene_from_json("// c\r{\"width\": 64}", "cr.json");
  EXPECT_EQ(s.width, 64);
  std::string e = error_of("// c\r{\"widht\": 64}");
  EXPECT_NE(e.find("unknown key 'widht'"), std::string::npos) << e;
  e = error_of("//\r\"\"");
  EXPECT_NE(e.find("must hold a JSON object"), std::string::npos) << e;
  e = error_of("//\r[\"f\", {\"a\": [1, 2]}, 3]");
  EXPECT_NE(e.find("must hold a JSON object"), std::string::npos) << e;
}

TEST(CliSceneJson, NumbersMustBeFiniteAndFit) {
  EXPECT_NE(error_of("{\n\"ambient\": 1e999}").find("scene.json:2:12: number overflow"), std::string::npos);
  EXPECT_NE(error_of("{\"ambient\": -1e39}").find("too large for a float"), std::string::npos);
  EXPECT_NE(error_of("{\"width\": 3000000000}").find("'width' is out of range"), std::string::npos);
  EXPECT_NE(error_of("{\"width\": -3000000000}").find("'width' is out of range"), std::string::npos);
  EXPECT_NE(error_of("{\"width\": 1.5}").find("'width' must be an integer"), std::string::npos);
  EXPECT_EQ(cgprog::scene_from_json("{\"width\": 300.0}", "s.json").width, 300);
}

TEST(CliSceneJson, WrongTypesNameTheKey) {
  EXPECT_NE(error_of("{\"camera\": {\"eye\": [0, \"1\", 2]}}").find("'camera.eye[1]' must be a number, got string"),
            std::string::npos);
  EXPECT_NE(error_of("{\"camera\": [1]}").find("'camera' must be an object, got array"), std::string::npos);
  EXPECT_NE(error_of("{\"LMd\": [1, 2, 3]}").find("'LMd' must be an array of 4 numbers, got 3"), std::string::npos);
  EXPECT_NE(error_of("{\"depthTest\": \"yes\"}").find("'depthTest' must be true or false"), std::string::npos);
  EXPECT_NE(error_of("{\"name\": 5}").find("'name' must be a string, got number"), std::string::npos);
  EXPECT_NE(error_of("{\"normalizeCube\": {\"format\": \"rgb9\"}}").find("unknown value 'rgb9' for 'normalizeCube.format'; valid values: "),
            std::string::npos);
  EXPECT_NE(error_of("{\"base\": \"nope\"}").find("unknown base scene 'nope'; built-in scenes: wall"), std::string::npos);
  EXPECT_NE(error_of("{\"width\": 1, \"width\": 2}").find("duplicate key 'width'"), std::string::npos);
  EXPECT_NE(error_of("[]").find("must hold a JSON object"), std::string::npos);
}

TEST(CliSceneJson, TextPosition) {
  EXPECT_EQ(cgprog::text_position("ab\ncd", 0).line, 1);
  EXPECT_EQ(cgprog::text_position("ab\ncd", 4).line, 2);
  EXPECT_EQ(cgprog::text_position("ab\ncd", 4).column, 2);
}

TEST(CliSceneJson, EnumNamesRoundTrip) {
  for (auto c : cgprog::names::all_cull_faces()) {
    cgp::CullFace back{};
    ASSERT_TRUE(cgprog::names::parse(cgprog::names::to_string(c), back));
    EXPECT_EQ(back, c);
  }
  for (auto m : cgprog::names::all_lane_modes()) {
    cgp::LaneMode back{};
    ASSERT_TRUE(cgprog::names::parse(cgprog::names::to_string(m), back));
    EXPECT_EQ(back, m);
  }
}

TEST(CliOutput, PathsAndChannels) {
  EXPECT_EQ(cgprog::dump_path_for("dir/out.png"), "dir/out.dump.exr");
  EXPECT_EQ(cgprog::frame_path("dir/out.png", 7), "dir/out_0007.png");
  EXPECT_EQ(cgprog::frame_path("out.exr", 12345), "out_12345.exr");
  EXPECT_EQ(cgprog::dump_channel_names("depth", 1), (std::vector<std::string>{"Z"}));
  EXPECT_EQ(cgprog::dump_channel_names("lightDir", 3), (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(cgprog::dump_channel_names("diffuse", 1), (std::vector<std::string>{"x"}));
  cgprog::ImageKind k{};
  EXPECT_TRUE(cgprog::image_kind("a.PNG", k));
  EXPECT_EQ(k, cgprog::ImageKind::Png);
  EXPECT_TRUE(cgprog::image_kind("a.exr", k));
  EXPECT_EQ(k, cgprog::ImageKind::Exr);
  EXPECT_FALSE(cgprog::image_kind("a.jpg", k));
}

TEST(CliOutput, IndexPageEscapesAndLinks) {
  cgprog::IndexEntry e{"a<b", "desc & more", "C8E1v_bumpWall", "C8E2f_bumpSurf", "a.png", 400, 300, 12.5, ""};
  cgprog::IndexEntry f{"bad", "", "v", "f", "", 1, 1, 0, "it failed"};
  std::string html = cgprog::index_html({e, f});
  EXPECT_NE(html.find("a&lt;b"), std::string::npos);
  EXPECT_NE(html.find("desc &amp; more"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"a.png\">"), std::string::npos);
  EXPECT_NE(html.find("400&times;300"), std::string::npos);
  EXPECT_NE(html.find("12.5 ms"), std::string::npos);
  EXPECT_NE(html.find("C8E1v_bumpWall"), std::string::npos);
  EXPECT_NE(html.find("failed: it failed"), std::string::npos);
}

}  // namespace
