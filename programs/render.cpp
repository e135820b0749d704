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

#include "programs/render_pairs.h"
#include "programs/camera.h"
#include "programs/fixed_function.h"
#include "programs/geometry.h"
#include "programs/scene.h"
#include "textures/image_io.h"
#include "textures/normalizers.h"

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
    out = texture_from_image(tex::read_image(t.path, tex::kTextureReadLimits), t.format);
  } else if (t.source == "height-image") {
    tex::ImageData img = tex::read_image(t.path, tex::kTextureReadLimits);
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

using namespace detail;

const std::vector<PairEntry>& registry() {
  static const std::vector<PairEntry> r = [] {
    std::vector<PairEntry> all = toolkit_pairs();
    for (auto part : {section85_pairs(), other_pairs(), other_pairs_b()}) all.insert(all.end(), part.begin(), part.end());
    return all;
  }();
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

bool uses_mipmaps(tex::Filter f) { return f != tex::Filter::Nearest && f != tex::Filter::Linear; }

/// "unit 0 normalMap: 2D brick 128² RGB8, 8 levels, linear_mipmap_linear / linear, repeat x repeat, exact,
/// LOD per quad" — what each texture unit does, and whether it selects mip levels at all.
std::string describe_2d(int unit, const char* name, const Texture2DSpec& t) {
  std::string src = t.source == "brick" || t.source == "decal-checker"
                        ? t.source + " " + std::to_string(t.size) + "x" + std::to_string(t.size)
                        : t.source + " '" + t.path + "'";
  const bool mips = t.mipmaps && uses_mipmaps(t.sampler.min_filter);
  return "unit " + std::to_string(unit) + " " + name + ": 2D " + src + " " + std::string(tex::to_string(t.format)) +
         (t.mipmaps ? ", mip chain" : ", 1 level") + ", " + std::string(tex::to_string(t.sampler.min_filter)) + " / " +
         std::string(tex::to_string(t.sampler.mag_filter)) + ", " + std::string(tex::to_string(t.sampler.wrap_s)) +
         " x " + std::string(tex::to_string(t.sampler.wrap_t)) + ", " +
         std::string(tex::to_string(t.sampler.precision)) +
         (mips ? ", LOD per quad" : ", no mip selection (one level is sampled)");
}

std::string describe_cube(int unit, const char* name, const CubeSpec& c) {
  std::string d = "unit " + std::to_string(unit) + " " + name + ": ";
  if (c.method != tex::NormalizeMethod::CubeMap)
    return d + "no texture: " + std::string(tex::to_string(c.method)) +
           (c.method == tex::NormalizeMethod::Math
                ? " (" + std::string(tex::to_string(static_cast<tex::MathNormalize>(c.math))) + ")"
                : "") +
           " normalization stands in for texCUBE";
  const bool mips = c.mipmaps && uses_mipmaps(c.sampler.min_filter);
  return d + "cube " + std::to_string(c.size) + "x" + std::to_string(c.size) + " " +
         std::string(tex::to_string(c.format)) + " " + std::string(tex::to_string(c.encoding)) + ", " +
         std::string(tex::to_string(c.sampler.min_filter)) + " / " + std::string(tex::to_string(c.sampler.mag_filter)) +
         ", " + (c.sampler.seamless ? "seamless" : "faces filtered separately") + ", " +
         std::string(tex::to_string(c.sampler.precision)) +
         (mips ? ", LOD per quad" : ", no mip selection") + (c.renormalize ? ", renormalized after the lookup" : "");
}

cgp::Explanation explanation(const Scene& s, const PairEntry& pair, const cgp::RasterState& st,
                             const cgp::Framebuffer& fb, cgp::LaneMode lanes) {
  cgp::Explanation e = pair.explain(st, fb, lanes);
  e.texture_units.push_back(describe_2d(0, "normalMap", s.normal_map));
  e.texture_units.push_back(describe_cube(1, "normalizeCube", s.normalize_cube));
  if (pair.cube_samplers > 1) e.texture_units.push_back(describe_cube(2, "normalizeCube2", s.normalize_cube));
  if (pair.decal && s.decal) e.texture_units.push_back(describe_2d(3, "decalMap", *s.decal));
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

RenderResult Renderer::render() { return render(impl_->pool.get()); }

RenderResult Renderer::render(cgp::ThreadPool* pool) {
  Prepared& p = *impl_;
  const Scene& s = p.scene;
  RenderResult r;
  r.framebuffer = cgp::Framebuffer(s.width, s.height, framebuffer_format(s, p.options));
  r.framebuffer.clear(f4(s.clear_color), 1.0f);
  // A new framebuffer's pages are first touched here, not inside the draw, so that the frame's
  // stage times and CPU time (what `cgpipe profile` measures) are the draw's work alone. A caller
  // that reuses a framebuffer gets the clear written by the draw's tiles instead.
  (void)r.framebuffer.rgba8();
  r.dump_names = p.pair->dump_names();
  r.dumps.requested = p.options.dumps;

  cgp::DrawOptions o;
  o.pool = pool;
  o.lanes = p.options.lanes;
  o.pixel_lanes = p.options.pixel_lanes;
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
          b.data = r.framebuffer.depth_image();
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
