// Built-in scenes (the Toolkit's 21–24 and the §8.4–8.5 extras), validation, the Toolkit's
// animation formulas, and the GLU matrices (camera.h).
#include <cmath>
#include <sstream>

#include "programs/camera.h"
#include "programs/scene.h"

namespace cgprog {

// ---- GLU matrices ---------------------------------------------------------------------------
cg::float4x4_t<float> glu_perspective(double fovy, double aspect, double z_near, double z_far) {
  const double glPi = 3.14159265358979323846;
  double radians = fovy / 2 * glPi / 180;
  double deltaZ = z_far - z_near;
  double sine = std::sin(radians);
  double cotangent = std::cos(radians) / sine;
  cg::float4x4_t<float> m{};
  m.row[0][0] = static_cast<float>(cotangent / aspect);
  m.row[1][1] = static_cast<float>(cotangent);
  m.row[2][2] = static_cast<float>(-(z_far + z_near) / deltaZ);
  m.row[3][2] = -1.0f;
  m.row[2][3] = static_cast<float>(-2 * z_near * z_far / deltaZ);
  m.row[3][3] = 0.0f;
  return m;
}

namespace {
void glu_normalize(float v[3]) {
  float r = static_cast<float>(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
  if (r == 0.0f) return;
  v[0] /= r;
  v[1] /= r;
  v[2] /= r;
}
void glu_cross(const float a[3], const float b[3], float c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
}  // namespace

cg::float4x4_t<float> glu_look_at(const vec3& eye, const vec3& center, const vec3& up_in) {
  float forward[3] = {center[0] - eye[0], center[1] - eye[1], center[2] - eye[2]};
  float up[3] = {up_in[0], up_in[1], up_in[2]};
  float side[3];
  glu_normalize(forward);
  glu_cross(forward, up, side);  // Side = forward x up
  glu_normalize(side);
  glu_cross(side, forward, up);  // Recompute up as: up = side x forward
  cg::float4x4_t<float> m{};
  for (int j = 0; j < 3; ++j) {
    m.row[0][j] = side[j];
    m.row[1][j] = up[j];
    m.row[2][j] = -forward[j];
  }
  m.row[3][3] = 1.0f;
  // glTranslated(-eye): column 3 = m0*x + m1*y + m2*z + m3, per row, in float
  const float x = -eye[0], y = -eye[1], z = -eye[2];
  for (int i = 0; i < 4; ++i) m.row[i][3] = m.row[i][0] * x + m.row[i][1] * y + m.row[i][2] * z + m.row[i][3];
  return m;
}

cg::float4x4_t<float> translate(const vec3& t) {
  cg::float4x4_t<float> m{};
  for (int i = 0; i < 4; ++i) m.row[i][i] = 1.0f;
  for (int i = 0; i < 3; ++i) m.row[i][3] = t[i];
  return m;
}

cg::float4x4_t<float> projection(const Camera& c, int width, int height) {
  double aspect = c.aspect > 0 ? double(c.aspect) : double(width) / double(height);
  return glu_perspective(c.fovy_degrees, aspect, c.z_near, c.z_far);
}

cg::float4x4_t<float> model_view_projection(const Scene& s) {
  return cg::mul(projection(s.camera, s.width, s.height), glu_look_at(s.camera.eye, s.camera.center, s.camera.up));
}

// ---- animation ------------------------------------------------------------------------------
Scene apply_animation(const Scene& in) {
  Scene s = in;
  const int n = in.animation.frame;
  if (n == 0) return s;  // frame 0 is the scene as written (the built-ins hold the Toolkit's start)
  const double myPi = 3.14159265358979323846;
  if (in.animation.kind == "light-orbit") {
    // 21/22 idle(): lightAngle += 0.008; if (lightAngle > 2*myPi) lightAngle -= 2*myPi;  (float variable)
    float a = in.light_angle;
    for (int i = 0; i < n; ++i) {
      a = static_cast<float>(double(a) + 0.008);
      if (double(a) > 2 * myPi) a = static_cast<float>(double(a) - 2 * myPi);
    }
    s.light_position = {static_cast<float>(12.5 * std::sin(double(a))), static_cast<float>(12.5 * std::cos(double(a))),
                        in.light_position[2]};
  } else if (in.animation.kind == "light-orbit-sweep") {
    // 23 (C# port, float): angle += 0.0125f per frame; z += ±0.125f, bouncing between 1 and 13.
    float a = in.light_angle, z = in.light_position[2], dz = 0.125f;
    for (int i = 0; i < n; ++i) {
      a += 0.0125f;
      if (double(a) > 2 * myPi) a = static_cast<float>(double(a) - 2 * myPi);
      z += dz;
      if (z >= 13.0f) dz = -0.125f;
      else if (z <= 1.0f) dz = 0.125f;
    }
    s.light_position = {static_cast<float>(5.1 * std::sin(double(a))), static_cast<float>(5.1 * std::cos(double(a))), z};
  } else if (in.animation.kind == "eye-orbit") {
    // 24 idle(): myEyeAngle += 0.05f; if (myEyeAngle > 2*3.14159) myEyeAngle -= 2*3.14159;
    float a = 0.0f;
    for (int i = 0; i < n; ++i) {
      a += 0.05f;
      if (double(a) > 2 * 3.14159) a = static_cast<float>(double(a) - 2 * 3.14159);
    }
    vec3 eye{static_cast<float>(18.0f * std::sin(double(a))), static_cast<float>(8.0f * std::sin(double(a))),
             static_cast<float>(18.0f * std::cos(double(a)))};
    s.camera.eye = eye;
    s.eye_position = eye;
  }
  return s;
}

// ---- built-in scenes ------------------------------------------------------------------------
std::vector<std::string> builtin_scene_names() {
  return {"wall", "specular-wall", "floor", "torus", "mesh", "decal-gloss", "torus-shadow-step", "torus-shadow-ramp"};
}

namespace {

Scene base_wall(const std::string& name) {
  Scene s;
  s.name = name;
  s.camera = Camera{};  // eye (0,0,20), fov 75, aspect w/h, 0.1..100
  s.geometry.shape = "wall";
  s.light_angle = 4.0f;
  s.light_position = {static_cast<float>(12.5 * std::sin(4.0)), static_cast<float>(12.5 * std::cos(4.0)), 4.0f};
  s.eye_position = s.camera.eye;
  s.animation.kind = "light-orbit";
  s.draw_light_marker = true;
  return s;
}

Scene base_torus(const std::string& name) {
  Scene s;
  s.name = name;
  s.vertex_program = "C8E6v_torus";
  s.fragment_program = "C8E4f_specSurf";
  s.camera.fovy_degrees = 60.0f;
  s.camera.aspect = 1.0f;  // gluPerspective(60, 1.0, 0.1, 100), set once: no reshape
  s.camera.eye = {0, 0, 18};
  s.eye_position = s.camera.eye;
  s.geometry.shape = "torus";
  s.geometry.rings = 40;
  s.geometry.sides = 20;
  s.geometry.ring_radius = 6.0f;
  s.geometry.tube_radius = 2.0f;
  s.light_position = {-8, 0, 15};
  s.ambient = 0.3f;
  s.LMd = {0.9f, 0.6f, 0.3f, 1.0f};
  s.LMs = {1.0f, 1.0f, 1.0f, 1.0f};
  s.animation.kind = "eye-orbit";
  s.draw_light_marker = false;
  return s;
}

}  // namespace

Scene builtin_scene(const std::string& name) {
  if (name == "wall") {
    Scene s = base_wall(name);
    s.description = "Cg Toolkit 21_bump_map_wall: C8E1v_bumpWall + C8E2f_bumpSurf, diffuse brick wall";
    s.vertex_program = "C8E1v_bumpWall";
    s.fragment_program = "C8E2f_bumpSurf";
    return s;
  }
  if (name == "specular-wall") {
    Scene s = base_wall(name);
    s.description = "Cg Toolkit 22_specular_bump_map: C8E3v_specWall + C8E4f_specSurf, diffuse + specular wall";
    s.vertex_program = "C8E3v_specWall";
    s.fragment_program = "C8E4f_specSurf";
    s.ambient = 0.2f;
    s.LMd = {0.8f, 0.7f, 0.2f, 0.0f};  // set with 3 components: .w stays 0
    s.LMs = {0.5f, 0.5f, 0.8f, 0.0f};
    return s;
  }
  if (name == "floor") {
    Scene s = base_wall(name);
    s.description = "Cg Toolkit 23_bump_map_floor (OpenCg port): C8E5v_bumpAny + C8E2f_bumpSurf, six-face room, back faces culled";
    s.vertex_program = "C8E5v_bumpAny";
    s.fragment_program = "C8E2f_bumpSurf";
    s.geometry.shape = "room";
    s.cull = cgp::CullFace::Back;
    s.light_position = {static_cast<float>(5.1 * std::sin(4.0)), static_cast<float>(5.1 * std::cos(4.0)), 4.0f};
    s.animation.kind = "light-orbit-sweep";
    return s;
  }
  if (name == "torus") {
    Scene s = base_torus(name);
    s.description = "Cg Toolkit 24_bump_map_torus: C8E6v_torus + C8E4f_specSurf, gold bumpy torus";
    return s;
  }
  if (name == "mesh") {
    Scene s = base_wall(name);
    s.description = "§8.4 any mesh: C8E5v_bumpAny + C8E2f_bumpSurf on a UV sphere (or geometry.shape \"obj\") with per-vertex tangents";
    s.vertex_program = "C8E5v_bumpAny";
    s.fragment_program = "C8E2f_bumpSurf";
    s.camera.fovy_degrees = 60.0f;
    s.geometry.shape = "sphere";
    s.geometry.rings = 48;  // slices
    s.geometry.sides = 24;  // stacks
    s.geometry.sphere_radius = 6.0f;
    s.light_position = {static_cast<float>(12.5 * std::sin(4.0)), static_cast<float>(12.5 * std::cos(4.0)), 10.0f};
    return s;
  }
  if (name == "decal-gloss") {
    Scene s = base_torus(name);
    s.description = "§8.5 decal + gloss: C8E6v_torus + C8_5f_decalGloss, procedural checker decal with gloss in alpha";
    s.fragment_program = "C8_5f_decalGloss";
    s.LMd = {1.0f, 1.0f, 1.0f, 1.0f};  // the light colour; the decal is the diffuse material
    Texture2DSpec d;
    d.source = "decal-checker";
    d.size = 128;
    d.format = tex::Format::RGBA8;
    d.mipmaps = true;
    s.decal = d;
    return s;
  }
  if (name == "torus-shadow-step") {
    Scene s = base_torus(name);
    s.description = "§8.5 geometric self-shadowing, step form: C8E6v_torus + C8_5f_specSurfShadowStep";
    s.fragment_program = "C8_5f_specSurfShadowStep";
    return s;
  }
  if (name == "torus-shadow-ramp") {
    Scene s = base_torus(name);
    s.description = "§8.5 geometric self-shadowing, x8 ramp: C8E6v_torus + C8_5f_specSurfShadowRamp";
    s.fragment_program = "C8_5f_specSurfShadowRamp";
    return s;
  }
  std::string list;
  for (const auto& n : builtin_scene_names()) list += (list.empty() ? "" : ", ") + n;
  throw SceneError("unknown scene '" + name + "'; built-in scenes: " + list);
}

// ---- validation -----------------------------------------------------------------------------
namespace {

struct Checker {
  std::string prefix;
  [[noreturn]] void fail(const std::string& msg) const { throw SceneError(prefix + msg); }
  template <class T>
  static std::string str(T v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  void finite(const char* field, float v) const {
    if (!std::isfinite(v)) fail(std::string(field) + " must be a finite number, got " + str(v));
  }
  template <size_t N>
  void finite(const char* field, const std::array<float, N>& v) const {
    for (size_t i = 0; i < N; ++i)
      if (!std::isfinite(v[i])) fail(std::string(field) + "[" + std::to_string(i) + "] must be a finite number, got " + str(v[i]));
  }
  void range(const std::string& field, long long v, long long lo, long long hi) const {
    if (v < lo || v > hi) fail(field + " must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(v));
  }
  void texture(const std::string& field, const Texture2DSpec& t) const {
    if (t.source == "brick" || t.source == "decal-checker") {
      range(field + ".size", t.size, 1, tex::kMaxTextureSize);
    } else if (t.source == "normal-image" || t.source == "height-image") {
      if (t.path.empty()) fail(field + ".path must name an image file for source '" + t.source + "'");
      range(field + ".channel", t.channel, 0, 3);
    } else {
      fail(field + ".source must be brick, normal-image, height-image or decal-checker, got '" + t.source + "'");
    }
    if (!std::isfinite(t.normal_map.scale)) fail(field + ".normal_map.scale must be a finite number");
    if (!std::isfinite(t.sampler.lod_bias)) fail(field + ".sampler.lod_bias must be a finite number");
  }
};

}  // namespace

void validate(const Scene& s) {
  Checker c{"scene '" + s.name + "': "};
  c.range("width", s.width, 1, cgp::kMaxFramebufferSize);
  c.range("height", s.height, 1, cgp::kMaxFramebufferSize);
  c.finite("clear_color", s.clear_color);

  const Camera& cam = s.camera;
  c.finite("camera.eye", cam.eye);
  c.finite("camera.center", cam.center);
  c.finite("camera.up", cam.up);
  c.finite("camera.fovy_degrees", cam.fovy_degrees);
  if (!(cam.fovy_degrees > 0.0f && cam.fovy_degrees < 180.0f))
    c.fail("camera.fovy_degrees must be in (0, 180), got " + Checker::str(cam.fovy_degrees));
  c.finite("camera.aspect", cam.aspect);
  if (cam.aspect < 0.0f) c.fail("camera.aspect must be > 0 (or 0 for width/height), got " + Checker::str(cam.aspect));
  c.finite("camera.z_near", cam.z_near);
  c.finite("camera.z_far", cam.z_far);
  if (!(cam.z_near > 0.0f)) c.fail("camera.z_near must be > 0, got " + Checker::str(cam.z_near));
  if (!(cam.z_far > cam.z_near)) c.fail("camera.z_far must be > camera.z_near, got " + Checker::str(cam.z_far));
  {
    double f[3], u[3];
    for (int i = 0; i < 3; ++i) f[i] = double(cam.center[i]) - cam.eye[i], u[i] = cam.up[i];
    double x[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    if (f[0] == 0 && f[1] == 0 && f[2] == 0) c.fail("camera.eye must differ from camera.center");
    if (x[0] == 0 && x[1] == 0 && x[2] == 0) c.fail("camera.up must not be parallel to the view direction");
  }

  bool known = false;
  for (const auto& p : program_pairs()) known = known || (p.vertex == s.vertex_program && p.fragment == s.fragment_program);
  if (!known) {
    std::string list;
    for (const auto& p : program_pairs()) list += (list.empty() ? "" : ", ") + p.vertex + "+" + p.fragment;
    c.fail("unknown program pair vertex_program '" + s.vertex_program + "' + fragment_program '" + s.fragment_program +
           "'; compiled pairs: " + list);
  }

  const Geometry& g = s.geometry;
  if (g.shape != "wall" && g.shape != "room" && g.shape != "torus" && g.shape != "sphere" && g.shape != "obj")
    c.fail("geometry.shape must be wall, room, torus, sphere or obj, got '" + g.shape + "'");
  if (g.shape == "obj" && g.obj_path.empty()) c.fail("geometry.obj_path must name an OBJ file for shape 'obj'");
  if (s.vertex_program == "C8E6v_torus" && g.shape != "torus")
    c.fail("vertex_program C8E6v_torus needs geometry.shape 'torus', got '" + g.shape + "'");
  c.range("geometry.rings", g.rings, g.shape == "sphere" ? 3 : 1, 4096);
  c.range("geometry.sides", g.sides, g.shape == "sphere" ? 2 : 1, 4096);
  c.finite("geometry.ring_radius", g.ring_radius);
  c.finite("geometry.tube_radius", g.tube_radius);
  c.finite("geometry.sphere_radius", g.sphere_radius);
  c.finite("geometry.obj_fit_radius", g.obj_fit_radius);
  if (!(g.sphere_radius > 0)) c.fail("geometry.sphere_radius must be > 0");
  if (g.obj_fit_radius < 0) c.fail("geometry.obj_fit_radius must be >= 0");

  c.finite("light_position", s.light_position);
  c.finite("light_angle", s.light_angle);
  c.finite("eye_position", s.eye_position);
  c.finite("ambient", s.ambient);
  c.finite("LMd", s.LMd);
  c.finite("LMs", s.LMs);

  c.texture("normal_map", s.normal_map);
  if (s.fragment_program == "C8_5f_decalGloss" && !s.decal)
    c.fail("decal must be set for fragment_program C8_5f_decalGloss");
  if (s.decal) c.texture("decal", *s.decal);

  c.range("normalize_cube.size", s.normalize_cube.size, 1, 4096);
  if (s.normalize_cube.encoding == tex::CubeEncoding::Toolkit && s.normalize_cube.format != tex::Format::RGB8)
    c.fail("normalize_cube.encoding 'toolkit' needs format rgb8, got '" +
           std::string(tex::to_string(s.normalize_cube.format)) + "'");

  const std::string& k = s.animation.kind;
  if (k != "none" && k != "light-orbit" && k != "light-orbit-sweep" && k != "eye-orbit")
    c.fail("animation.kind must be none, light-orbit, light-orbit-sweep or eye-orbit, got '" + k + "'");
  c.range("animation.frame", s.animation.frame, 0, 10'000'000);
}

}  // namespace cgprog
