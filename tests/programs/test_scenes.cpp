// Built-in scenes, validate() and the Toolkit animation formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "programs/scene.h"

using namespace cgprog;

namespace {
std::string validation_error(const Scene& s) {
  try {
    validate(s);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenes, EveryBuiltinValidates) {
  for (const auto& n : builtin_scene_names()) {
    Scene s = builtin_scene(n);
    EXPECT_EQ(s.name, n);
    EXPECT_NO_THROW(validate(s)) << n;
    EXPECT_FALSE(s.description.empty()) << n;
  }
}

TEST(Scenes, UnknownNameListsTheValidOnes) {
  try {
    builtin_scene("nope");
    FAIL();
  } catch (const SceneError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("'nope'"), std::string::npos);
    for (const auto& n : builtin_scene_names()) EXPECT_NE(m.find(n), std::string::npos) << n;
  }
}

TEST(Scenes, ToolkitSetups) {
  Scene w = builtin_scene("wall");
  EXPECT_EQ(w.vertex_program, "C8E1v_bumpWall");
  EXPECT_EQ(w.fragment_program, "C8E2f_bumpSurf");
  EXPECT_NEAR(w.light_position[0], -9.4600, 1e-4);  // spec §2.1
  EXPECT_NEAR(w.light_position[1], -8.1705, 1e-4);
  EXPECT_TRUE(w.draw_light_marker);
  Scene f = builtin_scene("floor");
  EXPECT_EQ(f.cull, cgp::CullFace::Back);
  EXPECT_EQ(f.geometry.shape, "room");
  Scene t = builtin_scene("torus");
  EXPECT_EQ(t.camera.fovy_degrees, 60.0f);
  EXPECT_EQ(t.camera.aspect, 1.0f);
  EXPECT_FALSE(t.draw_light_marker);
  EXPECT_EQ(t.ambient, 0.3f);
  EXPECT_EQ(t.LMd[3], 1.0f);
  Scene sw = builtin_scene("specular-wall");
  EXPECT_EQ(sw.LMd[3], 0.0f);  // set with 3 floats in the Toolkit
  EXPECT_TRUE(builtin_scene("decal-gloss").decal.has_value());
}

TEST(Validate, RejectsBadValuesNamingTheField) {
  Scene s = builtin_scene("wall");
  s.width = 0;
  EXPECT_EQ(validation_error(s), "scene 'wall': width must be 1..16384, got 0");
  s = builtin_scene("wall");
  s.height = 16385;
  EXPECT_NE(validation_error(s).find("height"), std::string::npos);
  for (float fov : {0.0f, 180.0f, -5.0f}) {
    s = builtin_scene("wall");
    s.camera.fovy_degrees = fov;
    EXPECT_NE(validation_error(s).find("camera.fovy_degrees"), std::string::npos) << fov;
  }
  s = builtin_scene("wall");
  s.light_position[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(validation_error(s).find("light_position[1]"), std::string::npos);
  s = builtin_scene("wall");
  s.fragment_program = "C8E4f_specSurf";  // needs halfAngle: C8E1v does not output it
  EXPECT_NE(validation_error(s).find("unknown program pair"), std::string::npos);
  s = builtin_scene("wall");
  s.camera.z_near = 0;
  EXPECT_NE(validation_error(s).find("camera.z_near"), std::string::npos);
  s = builtin_scene("wall");
  s.camera.z_far = 0.05f;
  EXPECT_NE(validation_error(s).find("camera.z_far"), std::string::npos);
  s = builtin_scene("wall");
  s.camera.eye = s.camera.center;
  EXPECT_NE(validation_error(s).find("camera.eye"), std::string::npos);
  s = builtin_scene("decal-gloss");
  s.decal.reset();
  EXPECT_NE(validation_error(s).find("decal"), std::string::npos);
  s = builtin_scene("wall");
  s.animation.kind = "spin";
  EXPECT_NE(validation_error(s).find("animation.kind"), std::string::npos);
  s = builtin_scene("torus");
  s.geometry.shape = "wall";
  EXPECT_NE(validation_error(s).find("C8E6v_torus"), std::string::npos);
  s = builtin_scene("mesh");
  s.geometry.shape = "obj";
  EXPECT_NE(validation_error(s).find("geometry.obj_path"), std::string::npos);
}

TEST(Animation, FrameZeroIsTheToolkitStart) {
  for (const auto& n : builtin_scene_names()) {
    Scene s = builtin_scene(n);
    Scene a = apply_animation(s);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(a.light_position[i], s.light_position[i], 1e-5) << n;
      EXPECT_NEAR(a.camera.eye[i], s.camera.eye[i], 1e-5) << n;
    }
  }
}

TEST(Animation, LightOrbitOfScenes21And22) {
  Scene s = builtin_scene("wall");
  s.animation.frame = 125;  // a = 4.0 + 125 · 0.008 = 5.0 (no wrap yet: 5 < 2π)
  Scene a = apply_animation(s);
  EXPECT_NEAR(a.light_position[0], 12.5 * std::sin(5.0), 1e-3);
  EXPECT_NEAR(a.light_position[1], 12.5 * std::cos(5.0), 1e-3);
  EXPECT_EQ(a.light_position[2], 4.0f);
  s.animation.frame = 400;  // 4 + 3.2 = 7.2 > 2π: wrapped once to 7.2 − 2π
  a = apply_animation(s);
  EXPECT_NEAR(a.light_position[0], 12.5 * std::sin(7.2 - 2 * M_PI), 2e-3);
}

TEST(Animation, FloorSweepBouncesBetween1And13) {
  Scene s = builtin_scene("floor");
  auto z_at = [&](int n) {
    s.animation.frame = n;
    return apply_animation(s).light_position[2];
  };
  EXPECT_EQ(z_at(1), 4.125f);   // starts at 4 going up by 0.125
  EXPECT_EQ(z_at(72), 13.0f);   // 4 + 72 · 0.125
  EXPECT_EQ(z_at(73), 12.875f); // and turns
  EXPECT_EQ(z_at(168), 1.0f);   // 13 − 96 · 0.125
  EXPECT_EQ(z_at(169), 1.125f);
  s.animation.frame = 80;  // a = 4 + 80 · 0.0125 = 5
  Scene a = apply_animation(s);
  EXPECT_NEAR(a.light_position[0], 5.1 * std::sin(5.0), 5e-4);
}

TEST(Animation, TorusEyeOrbit) {
  Scene s = builtin_scene("torus");
  s.animation.frame = 10;  // a = 0.5
  Scene a = apply_animation(s);
  EXPECT_NEAR(a.camera.eye[0], 18 * std::sin(0.5), 1e-4);
  EXPECT_NEAR(a.camera.eye[1], 8 * std::sin(0.5), 1e-4);
  EXPECT_NEAR(a.camera.eye[2], 18 * std::cos(0.5), 1e-4);
  EXPECT_EQ(a.eye_position, a.camera.eye);
  s.animation.frame = 126;  // 6.3 > 2·3.14159: wraps to 6.3 − 6.28318
  a = apply_animation(s);
  EXPECT_NEAR(a.camera.eye[0], 18 * std::sin(6.3 - 2 * 3.14159), 1e-3);
}

TEST(ProgramPairs, IncludeTheToolkitPairs) {
  auto pairs = program_pairs();
  auto has = [&](const char* v, const char* f) {
    for (auto& p : pairs)
      if (p.vertex == v && p.fragment == f) return true;
    return false;
  };
  EXPECT_TRUE(has("C8E1v_bumpWall", "C8E2f_bumpSurf"));
  EXPECT_TRUE(has("C8E3v_specWall", "C8E4f_specSurf"));
  EXPECT_TRUE(has("C8E5v_bumpAny", "C8E2f_bumpSurf"));
  EXPECT_TRUE(has("C8E6v_torus", "C8E4f_specSurf"));
  EXPECT_FALSE(has("C8E1v_bumpWall", "C8E4f_specSurf"));
}
