// Scene preparation for both renderers and the direct cgpipe draw loop.
#include "cgpipe_side.h"

#include <functional>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include "programs/C8E1v_bumpWall.h"
#include "programs/C8E2f_bumpSurf.h"
#include "programs/C8E3v_specWall.h"
#include "programs/C8E4f_specSurf.h"
#include "programs/C8E6v_torus.h"
#include "programs/camera.h"
#include "programs/geometry.h"
#include "textures/normalmap.h"
#include "textures/normcube.h"

namespace lpbench {

namespace {

/// The coverage-only fragment program: white wherever a fragment is shaded. It reads TEXCOORD0
/// (every Chapter 8 vertex program writes it) only because an Input needs one binding.
struct FlatWhite {
  struct Uniforms {};
  template <class L>
  struct Input {
    cg::float2_t<L> uv;  // : TEXCOORD0 (unused)
    static constexpr auto bindings() { return std::tuple{cg::bind(&Input::uv, cg::Semantic::TEXCOORD0, "uv")}; }
  };
  template <class L, class Ctx>
  static cg::float4_t<L> main(const Input<L>&, const Uniforms&, Ctx&) {
    return cg::float4_t<L>(L(1.0f));
  }
};

}  // namespace

BenchScene make_bench_scene(const std::string& name, int size, bool math_normalize) {
  BenchScene b;
  b.scene = cgprog::builtin_scene(name);
  cgprog::Scene& s = b.scene;
  s.width = s.height = size;
  s.draw_light_marker = false;
  s.animation.frame = 0;
  s.normalize_cube.method = math_normalize ? tex::NormalizeMethod::Math : tex::NormalizeMethod::CubeMap;
  s.normalize_cube.math = 0;  // MathNormalize::Float: v * (1 / sqrt(dot(v, v)))
  cgprog::validate(s);
  if (s.normal_map.source != "brick") throw std::runtime_error("scene " + name + ": normal map is not the brick map");

  auto nm = std::make_shared<tex::Texture2D>(
      tex::make_normal_map(tex::brick_height_field(s.normal_map.size), s.normal_map.normal_map, s.normal_map.format,
                           s.normal_map.mipmaps));
  auto cube = std::make_shared<tex::TextureCube>(tex::make_normalization_cube(
      s.normalize_cube.size, s.normalize_cube.format, s.normalize_cube.encoding, s.normalize_cube.mipmaps));
  if (nm->format() != tex::Format::RGB8 || cube->format() != tex::Format::RGB8)
    throw std::runtime_error("scene " + name + ": the bench uploads RGB8 textures only");
  b.normal_map = nm;
  b.cube = cube;

  RefScene& r = b.ref;
  r.name = name;
  r.width = r.height = size;
  r.clear_color = s.clear_color;
  r.depth_test = s.depth_test;
  r.math_normalize = math_normalize;
  if (s.cull != cgp::CullFace::None) throw std::runtime_error("scene " + name + ": culling is not ported");
  const std::string pair = s.vertex_program + "+" + s.fragment_program;
  if (pair == "C8E1v_bumpWall+C8E2f_bumpSurf") r.programs = ProgramPair::BumpWall;
  else if (pair == "C8E3v_specWall+C8E4f_specSurf") r.programs = ProgramPair::SpecularWall;
  else if (pair == "C8E6v_torus+C8E4f_specSurf") r.programs = ProgramPair::Torus;
  else throw std::runtime_error("scene " + name + ": program pair " + pair + " is not ported to GLSL");

  const cgprog::Mesh mesh = cgprog::load_geometry(s.geometry);
  r.indices = mesh.indices;
  r.vertices.clear();
  if (r.programs == ProgramPair::Torus) {
    r.floats_per_vertex = 2;
    for (const auto& p : mesh.parametric) r.vertices.insert(r.vertices.end(), {p[0], p[1]});
  } else {
    r.floats_per_vertex = 6;
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      const auto& p = mesh.positions[i];
      const auto& t = mesh.texcoords[i];
      r.vertices.insert(r.vertices.end(), {p[0], p[1], p[2], 1.0f, t[0], t[1]});
    }
  }
  // cgpipe's own matrix (gluPerspective x gluLookAt as GLU computes them), to GL column-major storage.
  const cg::float4x4_t<float> mvp = cgprog::model_view_projection(s);
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) r.model_view_proj[col * 4 + row] = mvp.row[row][col];
  r.light_position = s.light_position;
  r.eye_position = s.eye_position;
  r.torus_info = {s.geometry.ring_radius, s.geometry.tube_radius};
  r.ambient = s.ambient;
  r.LMd = s.LMd;
  r.LMs = s.LMs;
  r.normal_map.clear();
  for (int i = 0; i < nm->levels(); ++i) {
    const tex::Level& l = nm->level(i);
    r.normal_map.push_back({l.width, l.height, l.data});
  }
  r.cube_size = cube->size();
  for (int f = 0; f < 6; ++f) r.cube_faces[f] = cube->face(f).level(0).data;
  return b;
}

struct CgpipeRenderer::Impl {
  BenchScene bench;
  cgp::ThreadPool pool;
  cgp::Framebuffer fb;
  cgp::RasterState state;
  cg::float4_t<float> clear;
  std::function<void(cgp::FrameStats*)> frame;
  std::function<void()> coverage;

  Impl(const BenchScene& b, int threads)
      : bench(b), pool(threads), fb(b.scene.width, b.scene.height, cgp::FramebufferFormat{.depth = b.scene.depth_test}) {
    // Write the new planes' initial clear now (an access does), so that the first timed frame
    // does not also pay their first-touch page faults: llvmpipe's buffer exists before its first
    // frame too.
    (void)fb.rgba8();
    const cgprog::Scene& s = bench.scene;
    const RefScene& r = bench.ref;
    clear = {s.clear_color[0], s.clear_color[1], s.clear_color[2], s.clear_color[3]};
    state.topology = cgp::Topology::Triangles;
    state.cull = cgp::CullFace::None;
    state.depth_test = s.depth_test;
    state.depth_func = cgp::CompareFunc::Less;
    const cg::float4x4_t<float> mvp = cg::from_gl(r.model_view_proj.data());
    const cg::float3_t<float> light{s.light_position[0], s.light_position[1], s.light_position[2]};
    const cg::float3_t<float> eye{s.eye_position[0], s.eye_position[1], s.eye_position[2]};
    const tex::Sampler2D normal_map{bench.normal_map.get(), s.normal_map.sampler, 0};
    tex::SamplerCube cube{bench.cube.get(), s.normalize_cube.sampler, s.normalize_cube.method, s.normalize_cube.math,
                          s.normalize_cube.renormalize, 1};
    tex::SamplerCube cube2 = cube;
    cube2.unit = 2;

    switch (r.programs) {
      case ProgramPair::BumpWall: {
        using VP = cgprog::C8E1v_bumpWall;
        using FP = cgprog::C8E2f_bumpSurf;
        VP::Uniforms vu{light, mvp};
        FP::Uniforms fu{normal_map, cube};
        bind<VP, FP>(wall_vertices<VP>(), vu, fu);
        break;
      }
      case ProgramPair::SpecularWall: {
        using VP = cgprog::C8E3v_specWall;
        using FP = cgprog::C8E4f_specSurf;
        VP::Uniforms vu{};
        vu.lightPosition = light;
        vu.eyePosition = eye;
        vu.modelViewProj = mvp;
        FP::Uniforms fu{s.ambient, {s.LMd[0], s.LMd[1], s.LMd[2], s.LMd[3]}, {s.LMs[0], s.LMs[1], s.LMs[2], s.LMs[3]},
                        normal_map, cube, cube2};
        bind<VP, FP>(wall_vertices<VP>(), vu, fu);
        break;
      }
      case ProgramPair::Torus: {
        using VP = cgprog::C8E6v_torus;
        using FP = cgprog::C8E4f_specSurf;
        VP::Uniforms vu{};
        vu.lightPosition = light;
        vu.eyePosition = eye;
        vu.modelViewProj = mvp;
        vu.torusInfo = {r.torus_info[0], r.torus_info[1]};
        FP::Uniforms fu{s.ambient, {s.LMd[0], s.LMd[1], s.LMd[2], s.LMd[3]}, {s.LMs[0], s.LMs[1], s.LMs[2], s.LMs[3]},
                        normal_map, cube, cube2};
        std::vector<VP::Input<float>> v;
        for (size_t i = 0; i < r.vertices.size(); i += 2) v.push_back({{r.vertices[i], r.vertices[i + 1]}});
        bind<VP, FP>(std::move(v), vu, fu);
        break;
      }
    }
  }

  template <class VP>
  std::vector<typename VP::template Input<float>> wall_vertices() const {
    const RefScene& r = bench.ref;
    std::vector<typename VP::template Input<float>> v;
    for (size_t i = 0; i < r.vertices.size(); i += 6) {
      typename VP::template Input<float> in;
      in.position = {r.vertices[i], r.vertices[i + 1], r.vertices[i + 2], r.vertices[i + 3]};
      in.texCoord = {r.vertices[i + 4], r.vertices[i + 5]};
      v.push_back(in);
    }
    return v;
  }

  template <class VP, class FP>
  void bind(std::vector<typename VP::template Input<float>> vertices, const typename VP::Uniforms& vu,
            const typename FP::Uniforms& fu) {
    auto shared = std::make_shared<std::vector<typename VP::template Input<float>>>(std::move(vertices));
    const std::vector<uint32_t>* indices = &bench.ref.indices;
    frame = [this, shared, indices, vu, fu](cgp::FrameStats* stats) {
      fb.clear(clear, 1.0f);
      cgp::DrawOptions o{.pool = &pool, .lanes = cgp::LaneMode::Simd, .stats = stats};
      cgp::Pipeline<VP, FP>::draw(fb, state, *shared, *indices, vu, fu, o);
    };
    coverage = [this, shared, indices, vu]() {
      fb.clear({0, 0, 0, 0}, 1.0f);
      cgp::DrawOptions o{.pool = &pool, .lanes = cgp::LaneMode::Simd};
      cgp::Pipeline<VP, FlatWhite>::draw(fb, state, *shared, *indices, vu, FlatWhite::Uniforms{}, o);
    };
  }
};

CgpipeRenderer::CgpipeRenderer(const BenchScene& b, int threads) : impl_(std::make_unique<Impl>(b, threads)) {}
CgpipeRenderer::~CgpipeRenderer() = default;
void CgpipeRenderer::draw_frame(cgp::FrameStats* stats) { impl_->frame(stats); }
void CgpipeRenderer::draw_coverage() { impl_->coverage(); }
std::vector<uint8_t> CgpipeRenderer::rgba8() const { return impl_->fb.rgba8_image(); }  // a read: tiles stay clean
std::array<uint8_t, 4> CgpipeRenderer::clear_rgba8() const {
  cgp::Framebuffer probe(1, 1);
  probe.clear(impl_->clear, 1.0f);
  const uint8_t* p = probe.rgba8();
  return {p[0], p[1], p[2], p[3]};
}

}  // namespace lpbench
