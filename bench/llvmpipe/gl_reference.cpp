// OSMesa context, GL entry points and the GLSL ports of C8E1v, C8E2f, C8E3v, C8E4f and C8E6v.
// The ports follow the Cg text line by line (spec/cg-chapter8.md §1): the same operations in the
// same order, Cg's float3x3 rows written as three dot products, expand() as 2 * (c − 0.5).
#include "gl_reference.h"

#include <GL/glcorearb.h>
// osmesa.h includes GL/gl.h, whose declarations glcorearb.h already made.
#include <GL/osmesa.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace lpbench {

namespace {

// ---- GLSL ports --------------------------------------------------------------------------------

// Shared by every fragment program: Cg's expand() and the normalization cube lookup, or the math
// normalize standing in for it (tex::NormalizeMethod::Math: v * (1 / sqrt(dot(v, v))), then range
// compression, so that the program's expand() gives n back as in cgpipe).
constexpr const char* kFragmentPrelude = R"(
vec3 expand(vec3 v) { return (v - 0.5) * 2.0; }
#if NORMALIZE_MATH
vec3 texCUBE(samplerCube s, vec3 v) { vec3 n = v * (1.0 / sqrt(dot(v, v))); return 0.5 * n + 0.5; }
#else
vec3 texCUBE(samplerCube s, vec3 v) { return texture(s, v).rgb; }
#endif
vec3 tex2D(sampler2D s, vec2 uv) { return texture(s, uv).rgb; }
)";

// C8E1v_bumpWall: position float4 POSITION, texCoord float2 TEXCOORD0.
constexpr const char* kC8E1v = R"(
layout(location = 0) in vec4 position;
layout(location = 1) in vec2 texCoord;
out vec2 oTexCoord;        // TEXCOORD0
out vec3 lightDirection;   // TEXCOORD1
uniform vec3 lightPosition;   // object space
uniform mat4 modelViewProj;
void main() {
  gl_Position = modelViewProj * position;
  oTexCoord = texCoord;
  lightDirection = lightPosition - position.xyz;
}
)";

// C8E2f_bumpSurf.
constexpr const char* kC8E2f = R"(
in vec2 oTexCoord;        // normalMapTexCoord : TEXCOORD0
in vec3 lightDirection;   // lightDir : TEXCOORD1
out vec4 color;
uniform sampler2D normalMap;
uniform samplerCube normalizeCube;
void main() {
  vec3 normLightDir = expand(texCUBE(normalizeCube, lightDirection));
  vec3 normalTex = tex2D(normalMap, oTexCoord);
  vec3 normal = expand(normalTex);
  color = vec4(dot(normal, normLightDir));
}
)";

// C8E3v_specWall.
constexpr const char* kC8E3v = R"(
layout(location = 0) in vec4 position;
layout(location = 1) in vec2 texCoord;
out vec2 oTexCoord;        // TEXCOORD0
out vec3 lightDirection;   // TEXCOORD1
out vec3 halfAngle;        // TEXCOORD2
uniform vec3 lightPosition;   // object space
uniform vec3 eyePosition;     // object space
uniform mat4 modelViewProj;
void main() {
  gl_Position = modelViewProj * position;
  oTexCoord = texCoord;
  lightDirection = lightPosition - position.xyz;
  vec3 eyeDirection = eyePosition - position.xyz;
  halfAngle = normalize(normalize(lightDirection) + normalize(eyeDirection));
}
)";

// C8E4f_specSurf: both cube samplers are bound to the same cube texture, on units 1 and 2.
constexpr const char* kC8E4f = R"(
in vec2 oTexCoord;        // normalMapTexCoord : TEXCOORD0
in vec3 lightDirection;   // TEXCOORD1
in vec3 halfAngle;        // TEXCOORD2
out vec4 color;
uniform float ambient;
uniform vec4 LMd;   // light colour x diffuse material
uniform vec4 LMs;   // light colour x specular material
uniform sampler2D normalMap;
uniform samplerCube normalizeCube;
uniform samplerCube normalizeCube2;
void main() {
  vec3 normalTex = tex2D(normalMap, oTexCoord);
  vec3 normal = expand(normalTex);
  vec3 normLightDirTex = texCUBE(normalizeCube, lightDirection);
  vec3 normLightDir = expand(normLightDirTex);
  vec3 normHalfAngleTex = texCUBE(normalizeCube2, halfAngle);
  vec3 normHalfAngle = expand(normHalfAngleTex);
  float diffuse = clamp(dot(normal, normLightDir), 0.0, 1.0);   // saturate
  float specular = clamp(dot(normal, normHalfAngle), 0.0, 1.0);
  specular *= specular;   // ^2
  specular *= specular;   // ^4
  specular *= specular;   // ^8
  color = LMd * (ambient + diffuse) + LMs * specular;
}
)";

// C8E6v_torus: parametric float2 POSITION.
constexpr const char* kC8E6v = R"(
layout(location = 0) in vec2 parametric;
out vec2 oTexCoord;        // TEXCOORD0
out vec3 lightDirection;   // TEXCOORD1
out vec3 halfAngle;        // TEXCOORD2
uniform vec3 lightPosition;   // object space
uniform vec3 eyePosition;     // object space
uniform mat4 modelViewProj;
uniform vec2 torusInfo;
void main() {
  const float pi2 = 6.28318530;   // 2 times Pi
  // Stretch the texture coordinates: 6 repeats around the ring, 2 around the tube.
  oTexCoord = parametric * vec2(-6.0, 2.0);
  // Scale parametric coordinates to [0, 2 Pi].
  vec2 circles = pi2 * parametric;
  vec2 sinCircles = sin(circles);
  vec2 cosCircles = cos(circles);
  float M = torusInfo.x;   // ring radius
  float N = torusInfo.y;   // tube radius
  float rad = M + N * cosCircles.y;
  vec3 torusPosition = vec3(rad * cosCircles.x, rad * sinCircles.x, N * sinCircles.y);
  gl_Position = modelViewProj * vec4(torusPosition, 1.0);
  // Tangent, binormal, normal of the surface.
  vec3 dPds = vec3(-sinCircles.x * rad, cosCircles.x * rad, 0.0);
  vec3 norm_dPds = normalize(dPds);
  vec3 normal = vec3(cosCircles.x * cosCircles.y, sinCircles.x * cosCircles.y, sinCircles.y);
  vec3 dPdt = cross(normal, norm_dPds);
  // float3x3 rotation = float3x3(norm_dPds, dPdt, normal): rows, so mul(rotation, v) is 3 dots.
  vec3 eyeDirection = eyePosition - torusPosition;
  lightDirection = lightPosition - torusPosition;
  lightDirection = vec3(dot(norm_dPds, lightDirection), dot(dPdt, lightDirection), dot(normal, lightDirection));
  eyeDirection = vec3(dot(norm_dPds, eyeDirection), dot(dPdt, eyeDirection), dot(normal, eyeDirection));
  halfAngle = normalize(normalize(lightDirection) + normalize(eyeDirection));
}
)";

constexpr const char* kCoverage = R"(
out vec4 color;
void main() { color = vec4(1.0); }
)";

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string glsl_vertex_source(ProgramPair p) {
  std::string s = "#version 330 core\n";
  switch (p) {
    case ProgramPair::BumpWall: return s + kC8E1v;
    case ProgramPair::SpecularWall: return s + kC8E3v;
    case ProgramPair::Torus: return s + kC8E6v;
  }
  return s;
}

std::string glsl_fragment_source(ProgramPair p, bool math_normalize, bool coverage) {
  std::string s = "#version 330 core\n";
  if (coverage) return s + kCoverage;
  s += math_normalize ? "#define NORMALIZE_MATH 1\n" : "#define NORMALIZE_MATH 0\n";
  s += kFragmentPrelude;
  return s + (p == ProgramPair::BumpWall ? kC8E2f : kC8E4f);
}

// ---- GL entry points ---------------------------------------------------------------------------

#define LPBENCH_GL_FUNCTIONS(X)                                                               \
  X(PFNGLGETSTRINGPROC, GetString) X(PFNGLGETERRORPROC, GetError) X(PFNGLVIEWPORTPROC, Viewport) \
  X(PFNGLCLEARCOLORPROC, ClearColor) X(PFNGLCLEARDEPTHPROC, ClearDepth) X(PFNGLCLEARPROC, Clear) \
  X(PFNGLENABLEPROC, Enable) X(PFNGLDISABLEPROC, Disable) X(PFNGLDEPTHFUNCPROC, DepthFunc)       \
  X(PFNGLFINISHPROC, Finish) X(PFNGLPIXELSTOREIPROC, PixelStorei)                               \
  X(PFNGLCREATESHADERPROC, CreateShader) X(PFNGLSHADERSOURCEPROC, ShaderSource)                  \
  X(PFNGLCOMPILESHADERPROC, CompileShader) X(PFNGLGETSHADERIVPROC, GetShaderiv)                  \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) X(PFNGLDELETESHADERPROC, DeleteShader)          \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram) X(PFNGLATTACHSHADERPROC, AttachShader)                \
  X(PFNGLBINDFRAGDATALOCATIONPROC, BindFragDataLocation) X(PFNGLLINKPROGRAMPROC, LinkProgram)    \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv) X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)        \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram) X(PFNGLUSEPROGRAMPROC, UseProgram)                    \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) X(PFNGLUNIFORM1IPROC, Uniform1i)            \
  X(PFNGLUNIFORM1FPROC, Uniform1f) X(PFNGLUNIFORM2FVPROC, Uniform2fv)                            \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv) X(PFNGLUNIFORM4FVPROC, Uniform4fv)                          \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                                 \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)      \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) X(PFNGLGENBUFFERSPROC, GenBuffers)          \
  X(PFNGLBINDBUFFERPROC, BindBuffer) X(PFNGLBUFFERDATAPROC, BufferData)                          \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers) X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)  \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                                   \
  X(PFNGLDRAWELEMENTSPROC, DrawElements) X(PFNGLGENTEXTURESPROC, GenTextures)                    \
  X(PFNGLBINDTEXTUREPROC, BindTexture) X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                  \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D) X(PFNGLTEXPARAMETERIPROC, TexParameteri)                    \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)

struct GlReference::Gl {
#define LPBENCH_DECLARE(type, name) type name = nullptr;
  LPBENCH_GL_FUNCTIONS(LPBENCH_DECLARE)
#undef LPBENCH_DECLARE
};

GlReference::GlReference() : gl_(std::make_unique<Gl>()) {
  const int core[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                      OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                      OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  const int compat[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                        OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                        OSMESA_CONTEXT_MINOR_VERSION, 0, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(core, nullptr);
  if (!ctx) ctx = OSMesaCreateContextAttribs(compat, nullptr);
  if (!ctx) throw std::runtime_error("OSMesaCreateContextAttribs failed for core 3.3 and compatibility 3.0");
  ctx_ = ctx;
  make_current(16, 16);
#define LPBENCH_LOAD(type, name)                                                              \
  gl_->name = reinterpret_cast<type>(OSMesaGetProcAddress("gl" #name));                        \
  if (!gl_->name) throw std::runtime_error("OSMesaGetProcAddress(\"gl" #name "\") returned null");
  LPBENCH_GL_FUNCTIONS(LPBENCH_LOAD)
#undef LPBENCH_LOAD
  renderer_ = reinterpret_cast<const char*>(gl_->GetString(GL_RENDERER));
  version_ = reinterpret_cast<const char*>(gl_->GetString(GL_VERSION));
}

GlReference::~GlReference() {
  release_objects();
  OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

void GlReference::make_current(int width, int height) {
  if (width != width_ || height != height_ || color_.empty()) {
    color_.assign(static_cast<size_t>(width) * height * 4, 0);
    width_ = width;
    height_ = height;
  }
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), color_.data(), GL_UNSIGNED_BYTE, width, height))
    throw std::runtime_error("OSMesaMakeCurrent failed for " + std::to_string(width) + "x" + std::to_string(height));
}

void GlReference::release_objects() {
  if (!gl_ || !gl_->DeleteProgram) return;
  if (program_) gl_->DeleteProgram(program_);
  if (coverage_program_) gl_->DeleteProgram(coverage_program_);
  if (vao_) gl_->DeleteVertexArrays(1, &vao_);
  if (vbo_) gl_->DeleteBuffers(1, &vbo_);
  if (ebo_) gl_->DeleteBuffers(1, &ebo_);
  if (normal_map_) gl_->DeleteTextures(1, &normal_map_);
  if (cube_) gl_->DeleteTextures(1, &cube_);
  program_ = coverage_program_ = vao_ = vbo_ = ebo_ = normal_map_ = cube_ = 0;
}

unsigned GlReference::link(const std::string& vs, const std::string& fs) {
  Gl& g = *gl_;
  auto compile = [&](GLenum kind, const std::string& src) {
    GLuint s = g.CreateShader(kind);
    const char* text = src.c_str();
    g.ShaderSource(s, 1, &text, nullptr);
    g.CompileShader(s);
    GLint ok = 0;
    g.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      g.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw std::runtime_error(std::string(kind == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                               " shader does not compile: " + log);
    }
    return s;
  };
  GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  GLuint p = g.CreateProgram();
  g.AttachShader(p, v);
  g.AttachShader(p, f);
  g.BindFragDataLocation(p, 0, "color");
  g.LinkProgram(p);
  g.DeleteShader(v);
  g.DeleteShader(f);
  GLint ok = 0;
  g.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    g.GetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("program does not link: ") + log);
  }
  return p;
}

void GlReference::prepare(const RefScene& scene) {
  Gl& g = *gl_;
  release_objects();
  scene_ = scene;
  make_current(scene.width, scene.height);

  auto t0 = std::chrono::steady_clock::now();
  program_ = link(glsl_vertex_source(scene.programs), glsl_fragment_source(scene.programs, scene.math_normalize));
  coverage_program_ = link(glsl_vertex_source(scene.programs), glsl_fragment_source(scene.programs, false, true));
  compile_ms_ = ms_since(t0);

  t0 = std::chrono::steady_clock::now();
  g.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // Normal map: RGB8, its mip chain, LINEAR_MIPMAP_LINEAR / LINEAR, REPEAT (the Toolkit's state).
  g.GenTextures(1, &normal_map_);
  g.ActiveTexture(GL_TEXTURE0);
  g.BindTexture(GL_TEXTURE_2D, normal_map_);
  for (size_t i = 0; i < scene.normal_map.size(); ++i) {
    const TextureLevel& l = scene.normal_map[i];
    g.TexImage2D(GL_TEXTURE_2D, static_cast<GLint>(i), GL_RGB8, l.width, l.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 l.rgb.data());
  }
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, static_cast<GLint>(scene.normal_map.size()) - 1);
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                  scene.normal_map.size() > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  // Normalization cube: RGB8 faces, no mipmaps, LINEAR, CLAMP_TO_EDGE, not seamless.
  g.GenTextures(1, &cube_);
  g.ActiveTexture(GL_TEXTURE1);
  g.BindTexture(GL_TEXTURE_CUBE_MAP, cube_);
  for (int f = 0; f < 6; ++f)
    g.TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGB8, scene.cube_size, scene.cube_size, 0, GL_RGB,
                 GL_UNSIGNED_BYTE, scene.cube_faces[f].data());
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_BASE_LEVEL, 0);
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, 0);
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  g.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  g.ActiveTexture(GL_TEXTURE2);  // normalizeCube2: the same cube on a second unit
  g.BindTexture(GL_TEXTURE_CUBE_MAP, cube_);
  g.Disable(GL_TEXTURE_CUBE_MAP_SEAMLESS);

  g.GenVertexArrays(1, &vao_);
  g.BindVertexArray(vao_);
  g.GenBuffers(1, &vbo_);
  g.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  g.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(scene.vertices.size() * sizeof(float)), scene.vertices.data(),
               GL_STATIC_DRAW);
  g.GenBuffers(1, &ebo_);
  g.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  g.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(scene.indices.size() * sizeof(uint32_t)),
               scene.indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = scene.floats_per_vertex * static_cast<GLsizei>(sizeof(float));
  if (scene.programs == ProgramPair::Torus) {
    g.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, nullptr);
    g.EnableVertexAttribArray(0);
  } else {
    g.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, stride, nullptr);
    g.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(4 * sizeof(float)));
    g.EnableVertexAttribArray(0);
    g.EnableVertexAttribArray(1);
  }

  for (GLuint p : {program_, coverage_program_}) {
    g.UseProgram(p);
    auto loc = [&](const char* n) { return g.GetUniformLocation(p, n); };  // -1 (ignored) where unused
    g.UniformMatrix4fv(loc("modelViewProj"), 1, GL_FALSE, scene.model_view_proj.data());
    g.Uniform3fv(loc("lightPosition"), 1, scene.light_position.data());
    g.Uniform3fv(loc("eyePosition"), 1, scene.eye_position.data());
    g.Uniform2fv(loc("torusInfo"), 1, scene.torus_info.data());
    g.Uniform1f(loc("ambient"), scene.ambient);
    g.Uniform4fv(loc("LMd"), 1, scene.LMd.data());
    g.Uniform4fv(loc("LMs"), 1, scene.LMs.data());
    g.Uniform1i(loc("normalMap"), 0);
    g.Uniform1i(loc("normalizeCube"), 1);
    g.Uniform1i(loc("normalizeCube2"), 2);
  }
  g.Viewport(0, 0, scene.width, scene.height);
  if (scene.depth_test) {
    g.Enable(GL_DEPTH_TEST);
    g.DepthFunc(GL_LESS);
  } else {
    g.Disable(GL_DEPTH_TEST);
  }
  g.Disable(GL_CULL_FACE);
  g.Finish();
  upload_ms_ = ms_since(t0);
  if (GLenum e = g.GetError(); e != GL_NO_ERROR)
    throw std::runtime_error("GL error " + std::to_string(e) + " while preparing scene " + scene.name);
}

void GlReference::draw_frame() {
  Gl& g = *gl_;
  g.UseProgram(program_);
  g.ClearColor(scene_.clear_color[0], scene_.clear_color[1], scene_.clear_color[2], scene_.clear_color[3]);
  g.ClearDepth(1.0);
  g.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  g.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(scene_.indices.size()), GL_UNSIGNED_INT, nullptr);
  g.Finish();
}

void GlReference::draw_clear() {
  Gl& g = *gl_;
  g.ClearColor(scene_.clear_color[0], scene_.clear_color[1], scene_.clear_color[2], scene_.clear_color[3]);
  g.ClearDepth(1.0);
  g.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  g.Finish();
}

void GlReference::draw_coverage() {
  Gl& g = *gl_;
  g.UseProgram(coverage_program_);
  g.ClearColor(0, 0, 0, 0);
  g.ClearDepth(1.0);
  g.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  g.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(scene_.indices.size()), GL_UNSIGNED_INT, nullptr);
  g.Finish();
}

}  // namespace lpbench
