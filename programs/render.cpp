// render() / explain(): a scene -> its program pair -> one cgp::Pipeline<VP, FP> instantiation.
//
// The registry below lists every (vertex, fragment) pair compiled in. A pair is valid when the
// fragment program's inputs are outputs of the vertex program (the pipeline checks it at compile
// time): the diffuse programs (TEXCOORD0, 1) run after any vertex program, the specular ones
// (TEXCOORD0, 1, 2) after C8E3v and C8E6v.
//
// Per render: textures are built once (the brick normal map, the 32² cube unless a math method
// stands in for it, the decal), the framebuffer gets a depth buffer only when the scene tests depth,
// the bump-mapped geometry is drawn, then the fixed-function light marker (scenes 21–23).
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "programs/C8E1v_bumpWall.h"
#include "programs/C8E2f_bumpSurf.h"
#include "programs/C8E3v_specWall.h"
#include "programs/C8E4f_specSurf.h"
#include "programs/C8E5v_bumpAny.h"
#include "programs/C8E6v_torus.h"
#include "programs/C8_5f_bumpSurfShadowRamp.h"
#include "programs/C8_5f_bumpSurfShadowStep.h"
#include "programs/C8_5f_decalGloss.h"
#include "programs/C8_5f_specSurfShadowRamp.h"
#include "programs/C8_5f_specSurfShadowStep.h"
#include "programs/camera.h"
#include "programs/fixed_function.h"
#include "programs/geometry.h"
#include "programs/scene.h"
#include "textures/image_io.h"

namespace cgprog {
namespace {

// ---- textures -------------------------------------------------------------------------------
/// Image rows come top row first; texture rows are t = 0 first (GL upload order): flip.
tex::Texture2D texture_from_image(const tex::ImageData& img, tex::Format format) {
  const int nc = tex::channels(format);
  std::vector<float> v(static_cast<size_t>(img.width) * img.height * nc);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < nc; ++c) {
        float val = c < img.channels ? img.at(x, img.height - 1 - y, c) : (c == 3 ? 1.0f : 0.0f);
        v[(static_cast<size_t>(y) * img.width + x) * nc + c] = val;
      }
  return tex::Texture2D::from_floats(format, img.width, img.height, v);
}

/// The procedural decal for decal-gloss: an 8 x 8 checker of brick red (gloss 1) and cream (gloss 0.25).
tex::Texture2D decal_checker(int size, tex::Format format) {
  const int nc = tex::channels(format);
  std::vector<float> v(static_cast<size_t>(size) * size * nc);
  const int cell = std::max(1, size / 8);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      bool odd = ((x / cell) + (y / cell)) % 2 != 0;
      const float a[4] = {0.80f, 0.30f, 0.15f, 1.00f}, b[4] = {0.95f, 0.90f, 0.75f, 0.25f};
      const float* c = odd ? b : a;
      for (int k = 0; k < nc; ++k) v[(static_cast<size_t>(y) * size + x) * nc + k] = c[k];
    }
  return tex::Texture2D::from_floats(format, size, size, v);
}

tex::Texture2D build_texture(const Texture2DSpec& t, bool normals) {
  tex::Texture2D out;
  if (t.source == "brick") {
    return tex::make_normal_map(tex::brick_height_field(t.size), t.normal_map, t.format, t.mipmaps);
  } else if (t.source == "decal-checker") {
    out = decal_checker(t.size, t.format);
  } else if (t.source == "normal-image") {
    out = texture_from_image(tex::read_image(t.path), t.format);
  } else if (t.source == "height-image") {
    tex::ImageData img = tex::read_image(t.path);
    if (t.channel >= img.channels)
      throw SceneError(t.path + ": channel " + std::to_string(t.channel) + " requested, the image has " +
                       std::to_string(img.channels));
    tex::HeightField hf;
    hf.width = img.width;
    hf.height = img.height;
    hf.h.resize(static_cast<size_t>(img.width) * img.height);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) hf.h[static_cast<size_t>(y) * img.width + x] = img.at(x, img.height - 1 - y, t.channel);
    return tex::make_normal_map(hf, t.normal_map, t.format, t.mipmaps);
  } else {
    throw SceneError("unknown texture source '" + t.source + "'");
  }
  if (t.mipmaps) out.generate_mipmaps(normals ? tex::MipFilter::NormalAverage : tex::MipFilter::Box);
  return out;
}

// ---- per-program vertex data and uniforms ---------------------------------------------------
template <class VP>
std::vector<typename VP::template Input<float>> vertices(const Mesh& m) {
  std::vector<typename VP::template Input<float>> out(m.vertex_count());
  for (size_t i = 0; i < out.size(); ++i) {
    auto& v = out[i];
    const vec3& p = m.positions[i];
    if constexpr (std::is_same_v<VP, C8E6v_torus>) {
      v.parametric = {m.parametric[i][0], m.parametric[i][1]};
    } else if constexpr (std::is_same_v<VP, C8E5v_bumpAny>) {
      v.position = {p[0], p[1], p[2]};
      v.normal = {m.normals[i][0], m.normals[i][1], m.normals[i][2]};
      v.tangent = {m.tangents[i][0], m.tangents[i][1], m.tangents[i][2]};
      v.texCoord = {m.texcoords[i][0], m.texcoords[i][1]};
    } else if constexpr (std::is_same_v<VP, FixedFunction_unlitVertex>) {
      v.position = {p[0], p[1], p[2], 1.0f};
    } else {  // C8E1v, C8E3v
      v.position = {p[0], p[1], p[2], 1.0f};
      v.texCoord = {m.texcoords[i][0], m.texcoords[i][1]};
    }
  }
  return out;
}

cg::float3_t<float> f3(const vec3& v) { return {v[0], v[1], v[2]}; }
cg::float4_t<float> f4(const vec4& v) { return {v[0], v[1], v[2], v[3]}; }

template <class VP>
typename VP::Uniforms vertex_uniforms(const Scene& s, const cg::float4x4_t<float>& mvp) {
  typename VP::Uniforms u{};
  u.lightPosition = f3(s.light_position);
  u.modelViewProj = mvp;
  if constexpr (requires { u.eyePosition; }) u.eyePosition = f3(s.eye_position);
  if constexpr (requires { u.torusInfo; }) u.torusInfo = {s.geometry.ring_radius, s.geometry.tube_radius};
  return u;
}

/// Texture units as the Toolkit binds them: normal map 0, the cube on 1 and 2, the decal on 3.
struct Bound {
  tex::Sampler2D normalMap, decalMap;
  tex::SamplerCube cube1, cube2;
};

template <class FP>
typename FP::Uniforms fragment_uniforms(const Scene& s, const Bound& b) {
  typename FP::Uniforms u{};
  u.normalMap = b.normalMap;
  u.normalizeCube = b.cube1;
  if constexpr (requires { u.normalizeCube2; }) u.normalizeCube2 = b.cube2;
  if constexpr (requires { u.ambient; }) u.ambient = s.ambient;
  if constexpr (requires { u.LMd; }) u.LMd = f4(s.LMd);
  if constexpr (requires { u.LMs; }) u.LMs = f4(s.LMs);
  if constexpr (requires { u.lightColor; }) u.lightColor = f4(s.LMd);
  if constexpr (requires { u.decalMap; }) u.decalMap = b.decalMap;
  return u;
}

template <class FP>
std::vector<std::string> fragment_dump_names() {
  std::vector<std::string> names{"depth"};
  std::apply([&](const auto&... bnd) { (names.emplace_back(bnd.name), ...); },
             FP::template Input<float>::bindings());
  for (auto n : FP::kRecorded)
    if (std::find(names.begin(), names.end(), n) == names.end()) names.emplace_back(n);
  return names;
}

// ---- the registry ---------------------------------------------------------------------------
struct Prepared;
using Drawer = std::function<void(cgp::Framebuffer&, const cgp::DrawOptions&)>;

struct PairEntry {
  const char* vertex;
  const char* fragment;
  Drawer (*prepare)(const Prepared&);
  cgp::Explanation (*explain)(const cgp::RasterState&, const cgp::Framebuffer&, cgp::LaneMode);
  std::vector<std::string> (*dump_names)();
};

struct Prepared {
  Scene scene;
  RenderOptions options;
  Mesh mesh;
  tex::Texture2D normal_map;
  std::optional<tex::Texture2D> decal;
  std::optional<tex::TextureCube> cube;
  Bound bound;
  cgp::RasterState state;
  cg::float4x4_t<float> mvp{};
  const PairEntry* pair = nullptr;
  Drawer draw;
  Drawer draw_marker;
  std::unique_ptr<cgp::ThreadPool> pool;
};

template <class VP, class FP>
Drawer prepare_pair(const Prepared& p) {
  auto verts = vertices<VP>(p.mesh);
  auto vu = vertex_uniforms<VP>(p.scene, p.mvp);
  auto fu = fragment_uniforms<FP>(p.scene, p.bound);
  const std::vector<uint32_t>* idx = &p.mesh.indices;
  const cgp::RasterState* st = &p.state;
  return [verts = std::move(verts), vu, fu, idx, st](cgp::Framebuffer& fb, const cgp::DrawOptions& o) {
    cgp::Pipeline<VP, FP>::draw(fb, *st, verts, *idx, vu, fu, o);
  };
}

template <class VP, class FP>
PairEntry entry() {
  return {VP::kName, FP::kName, &prepare_pair<VP, FP>,
          [](const cgp::RasterState& s, const cgp::Framebuffer& fb, cgp::LaneMode l) {
            return cgp::Pipeline<VP, FP>::explain(s, fb, l);
          },
          &fragment_dump_names<FP>};
}

const std::vector<PairEntry>& registry() {
  static const std::vector<PairEntry> r = {
      // the Toolkit's pairs first
      entry<C8E1v_bumpWall, C8E2f_bumpSurf>(),
      entry<C8E3v_specWall, C8E4f_specSurf>(),
      entry<C8E5v_bumpAny, C8E2f_bumpSurf>(),
      entry<C8E6v_torus, C8E4f_specSurf>(),
      // §8.5 on the torus
      entry<C8E6v_torus, C8_5f_decalGloss>(),
      entry<C8E6v_torus, C8_5f_specSurfShadowStep>(),
      entry<C8E6v_torus, C8_5f_specSurfShadowRamp>(),
      // other valid combinations
      entry<C8E3v_specWall, C8E2f_bumpSurf>(),
      entry<C8E6v_torus, C8E2f_bumpSurf>(),
      entry<C8E1v_bumpWall, C8_5f_bumpSurfShadowStep>(),
      entry<C8E1v_bumpWall, C8_5f_bumpSurfShadowRamp>(),
      entry<C8E5v_bumpAny, C8_5f_bumpSurfShadowStep>(),
      entry<C8E5v_bumpAny, C8_5f_bumpSurfShadowRamp>(),
      entry<C8E6v_torus, C8_5f_bumpSurfShadowStep>(),
      entry<C8E6v_torus, C8_5f_bumpSurfShadowRamp>(),
      entry<C8E3v_specWall, C8_5f_specSurfShadowStep>(),
      entry<C8E3v_specWall, C8_5f_specSurfShadowRamp>(),
      entry<C8E3v_specWall, C8_5f_decalGloss>(),
  };
  return r;
}

const PairEntry* find_pair(const Scene& s) {
  for (const auto& e : registry())
    if (s.vertex_program == e.vertex && s.fragment_program == e.fragment) return &e;
  return nullptr;
}

using MarkerPipeline = cgp::Pipeline<FixedFunction_unlitVertex, FixedFunction_unlitFragment>;

cgp::FramebufferFormat framebuffer_format(const Scene& s, const RenderOptions& o) {
  return {.depth = s.depth_test, .float_color = o.float_color};
}

cgp::RasterState raster_state(const Scene& s) {
  cgp::RasterState st;
  st.topology = cgp::Topology::Triangles;
  st.cull = s.cull;
  st.front = cgp::FrontFace::CCW;
  st.depth_test = s.depth_test;
  st.depth_func = cgp::CompareFunc::Less;
  return st;
}

cgp::Explanation explanation(const Scene& s, const PairEntry& pair, const cgp::RasterState& st,
                             const cgp::Framebuffer& fb, cgp::LaneMode lanes) {
  cgp::Explanation e = pair.explain(st, fb, lanes);
  e.stages.insert(e.stages.begin(), "program pair " + s.vertex_program + " + " + s.fragment_program);
  if (s.draw_light_marker)
    e.stages.push_back("then the light marker: fixed-function unlit sphere (r 0.4, 12x12, colour (0.8, 0.8, 0.1))" +
                       std::string(s.depth_test ? ", depth-tested" : ""));
  return e;
}

}  // namespace

std::vector<ProgramPair> program_pairs() {
  std::vector<ProgramPair> out;
  for (const auto& e : registry()) out.push_back({e.vertex, e.fragment});
  return out;
}

// ---- Renderer -------------------------------------------------------------------------------
struct Renderer::Impl : Prepared {};

Renderer::Renderer(const Scene& scene_in, const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  validate(scene_in);
  Prepared& p = *impl_;
  p.scene = apply_animation(scene_in);
  p.options = options;
  const Scene& s = p.scene;
  p.pair = find_pair(s);
  if (!p.pair) throw SceneError("scene '" + s.name + "': no compiled program pair");  // validate() said so first

  // --dump names are checked before any work
  if (!options.dumps.empty()) {
    auto valid = p.pair->dump_names();
    for (const auto& d : options.dumps)
      if (d != "color" && std::find(valid.begin(), valid.end(), d) == valid.end()) {
        std::string list;
        for (const auto& n : valid) list += (list.empty() ? "" : ", ") + n;
        throw SceneError("scene '" + s.name + "': --dump '" + d + "' is not a value of " + s.fragment_program +
                         "; valid names: " + list);
      }
  }

  p.mesh = load_geometry(s.geometry);
  p.normal_map = build_texture(s.normal_map, true);
  p.bound.normalMap = {&p.normal_map, s.normal_map.sampler, 0};
  if (s.decal) {
    p.decal = build_texture(*s.decal, false);
    p.bound.decalMap = {&*p.decal, s.decal->sampler, 3};
  }
  const CubeSpec& c = s.normalize_cube;
  if (c.method == tex::NormalizeMethod::CubeMap)
    p.cube = tex::make_normalization_cube(c.size, c.format, c.encoding, c.mipmaps);
  for (int unit : {1, 2}) {
    tex::SamplerCube sc;
    sc.texture = p.cube ? &*p.cube : nullptr;
    sc.state = c.sampler;
    sc.method = c.method;
    sc.math = c.math;
    sc.renormalize = c.renormalize;
    sc.unit = unit;
    (unit == 1 ? p.bound.cube1 : p.bound.cube2) = sc;
  }

  p.state = raster_state(s);
  p.mvp = model_view_projection(s);
  p.draw = p.pair->prepare(p);

  if (s.draw_light_marker) {
    // glPushMatrix; glTranslatef(light); glutSolidSphere(0.4, 12, 12) with glColor3f(0.8, 0.8, 0.1)
    auto marker = std::make_shared<Mesh>(make_uv_sphere(0.4f, 12, 12));
    auto verts = vertices<FixedFunction_unlitVertex>(*marker);
    FixedFunction_unlitVertex::Uniforms vu;
    vu.modelViewProj = cg::mul(projection(s.camera, s.width, s.height),
                               cg::mul(glu_look_at(s.camera.eye, s.camera.center, s.camera.up), translate(s.light_position)));
    vu.color = {0.8f, 0.8f, 0.1f, 1.0f};
    const cgp::RasterState* st = &p.state;
    p.draw_marker = [marker, verts = std::move(verts), vu, st](cgp::Framebuffer& fb, const cgp::DrawOptions& o) {
      MarkerPipeline::draw(fb, *st, verts, marker->indices, vu, {}, o);
    };
  }

  int threads = options.threads < 0 ? cgp::default_thread_count() : options.threads;
  if (threads > 0) p.pool = std::make_unique<cgp::ThreadPool>(threads);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const Scene& Renderer::scene() const { return impl_->scene; }

cgp::Explanation Renderer::explain() const {
  const Prepared& p = *impl_;
  cgp::Framebuffer fb(p.scene.width, p.scene.height, framebuffer_format(p.scene, p.options));
  return explanation(p.scene, *p.pair, p.state, fb, p.options.lanes);
}

RenderResult Renderer::render() {
  Prepared& p = *impl_;
  const Scene& s = p.scene;
  RenderResult r;
  r.framebuffer = cgp::Framebuffer(s.width, s.height, framebuffer_format(s, p.options));
  r.framebuffer.clear(f4(s.clear_color), 1.0f);
  r.dump_names = p.pair->dump_names();
  r.dumps.requested = p.options.dumps;

  cgp::DrawOptions o;
  o.pool = p.pool.get();
  o.lanes = p.options.lanes;
  o.stats = p.options.stats ? &r.stats : nullptr;
  o.dumps = p.options.dumps.empty() ? nullptr : &r.dumps;
  p.draw(r.framebuffer, o);
  if (p.draw_marker) {
    cgp::DrawOptions om = o;
    om.dumps = nullptr;
    p.draw_marker(r.framebuffer, om);
    // the marker changes the depth buffer: a "depth" dump shows the final one
    if (o.dumps && r.framebuffer.depth())
      for (auto& b : r.dumps.buffers)
        if (b.name == "depth")
          b.data.assign(r.framebuffer.depth(),
                        r.framebuffer.depth() + static_cast<size_t>(s.width) * static_cast<size_t>(s.height));
  }
  r.explanation = explanation(s, *p.pair, p.state, r.framebuffer, p.options.lanes);
  return r;
}

RenderResult render(const Scene& scene, const RenderOptions& options) { return Renderer(scene, options).render(); }

cgp::Explanation explain(const Scene& scene, const RenderOptions& options) {
  validate(scene);
  Scene s = apply_animation(scene);
  cgp::Framebuffer fb(s.width, s.height, framebuffer_format(s, options));
  return explanation(s, *find_pair(s), raster_state(s), fb, options.lanes);
}

}  // namespace cgprog
