// Pipeline<VP, FP>: the draw call (the vertex stage on the caller's thread unless the draw has
// kParallelVertexMin vertices or more; assembly on the caller; clipping, setup and binning on the
// caller unless it has kParallelSetupMin triangles or more; tiles in parallel), and explain().
// Included from pipeline.h.
//
// Stage split, as in llvmpipe: setup.h turns primitives into per-tile bins (lp_setup/lp_scene),
// raster.h consumes one tile's bin (lp_rast). Each draw completes before it returns.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <time.h>
#include <vector>

#include "counters.h"
#include "pipeline.h"
#include "raster.h"
#include "setup.h"
#include "varyings.h"

namespace cgp {

namespace detail {

/// Primitive assembly: calls emit(i0, i1, i2) (positions in `seq`) for each triangle of one run
/// of vertices (a strip/fan between primitive restarts). GL orders: strips alternate winding
/// (odd triangles i+1, i, i+2), fans (0, i+1, i+2), quads (a,b,c,d) -> (a,b,c), (a,c,d), quad
/// strips quad k = (2k, 2k+1, 2k+3, 2k+2) split the same way.
template <class Seq, class Emit>
void assemble_run(Topology topo, const Seq& seq, size_t n, Emit&& emit) {
  switch (topo) {
    case Topology::Triangles:
      for (size_t i = 0; i + 2 < n; i += 3) emit(seq(i), seq(i + 1), seq(i + 2));
      break;
    case Topology::TriangleStrip:
      for (size_t i = 0; i + 2 < n; ++i) {
        if (i & 1) emit(seq(i + 1), seq(i), seq(i + 2));
        else emit(seq(i), seq(i + 1), seq(i + 2));
      }
      break;
    case Topology::TriangleFan:
      for (size_t i = 1; i + 1 < n; ++i) emit(seq(0), seq(i), seq(i + 1));
      break;
    case Topology::Quads:
      for (size_t i = 0; i + 3 < n; i += 4) {
        emit(seq(i), seq(i + 1), seq(i + 2));
        emit(seq(i), seq(i + 2), seq(i + 3));
      }
      break;
    case Topology::QuadStrip:
      for (size_t k = 0; 2 * k + 3 < n; ++k) {
        const auto a = seq(2 * k), b = seq(2 * k + 1), c = seq(2 * k + 3), d = seq(2 * k + 2);
        emit(a, b, c);
        emit(a, c, d);
      }
      break;
  }
}

template <class Emit>
void assemble(Topology topo, size_t vertex_count, std::span<const uint32_t> indices, Emit&& emit) {
  if (indices.empty()) {
    assemble_run(topo, [](size_t i) { return static_cast<uint32_t>(i); }, vertex_count, emit);
    return;
  }
  size_t start = 0;
  for (size_t i = 0; i <= indices.size(); ++i) {
    if (i == indices.size() || indices[i] == kPrimitiveRestart) {
      const uint32_t* base = indices.data() + start;
      assemble_run(topo, [base](size_t k) { return base[k]; }, i - start, emit);
      start = i + 1;
    }
  }
}

inline const char* to_string(Topology t) {
  switch (t) {
    case Topology::Triangles: return "triangles";
    case Topology::TriangleStrip: return "triangle_strip";
    case Topology::TriangleFan: return "triangle_fan";
    case Topology::Quads: return "quads";
    case Topology::QuadStrip: return "quad_strip";
  }
  return "?";
}
inline const char* to_string(CullFace c) {
  switch (c) {
    case CullFace::None: return "none";
    case CullFace::Back: return "back";
    case CullFace::Front: return "front";
    case CullFace::FrontAndBack: return "front_and_back";
  }
  return "?";
}
inline const char* to_string(CompareFunc f) {
  constexpr const char* n[] = {"never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always"};
  return n[static_cast<int>(f)];
}

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
/// CPU time of the calling thread, in milliseconds.
inline double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// Writes a pending clear into one tile (clipped to the framebuffer), row by row from a
/// prepared row of clear values: cache-hot for the shading that follows in the same job.
template <int K>
void clear_tile(const RasterShared<K>& sh, int tiles_x, uint32_t tile) {
  const ClearValue& c = *sh.clear;
  const int tx = static_cast<int>(tile % static_cast<uint32_t>(tiles_x));
  const int ty = static_cast<int>(tile / static_cast<uint32_t>(tiles_x));
  const int x0 = tx * kTileSize, x1 = std::min(x0 + kTileSize, sh.W);
  const int y0 = ty * kTileSize, y1 = std::min(y0 + kTileSize, sh.H);
  const size_t n = static_cast<size_t>(x1 - x0);
  alignas(64) uint8_t row8[kTileSize * 4];
  alignas(64) float row32[kTileSize * 4];
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(&row8[4 * i], c.rgba8, 4);
    std::memcpy(&row32[4 * i], c.rgba32f, sizeof c.rgba32f);
  }
  for (int y = y0; y < y1; ++y) {
    const size_t p = static_cast<size_t>(y) * static_cast<size_t>(sh.pitch) + static_cast<size_t>(x0);
    std::memcpy(sh.rgba8 + 4 * p, row8, 4 * n);
    if (sh.rgba32f) std::memcpy(sh.rgba32f + 4 * p, row32, 4 * n * sizeof(float));
    if (sh.depth_plane) std::fill_n(sh.depth_plane + p, n, c.depth);
  }
}

/// A draw's jobs in S parts, one per thread of the pool (ThreadPool::parallel_for's home
/// ranges): part s is stretch s of the tiles to shade (`active`, row-major) followed by stretch s
/// of the tiles to clear only (with a pending clear, `all` > 0: every other tile of the `all`,
/// also row-major; is_active[t] is then set for the tiles to shade). Stretch s of a list of n is
/// its entries ThreadPool::home_begin(n, S, s) onwards, so part s starts within one entry of
/// thread s's home range. Then a thread shades about the same tiles every frame, whose
/// framebuffer and depth lines are still in its core's caches from the frame before, and the
/// threads write far apart (other tile rows, other pages). Measured on the 2-core development VM,
/// wall at 2048²: with fixed parts each thread ran at its one-thread speed; with every job taken
/// by whichever thread was free (so each tile on either core, by turns), 10–17 % slower. The
/// image does not depend on the order.
inline void order_tiles(std::span<const uint32_t> active, size_t all, int S, std::vector<uint8_t>& is_active,
                        std::vector<uint32_t>& idle, std::vector<uint32_t>& out) {
  out.clear();
  if (all == 0) {
    out.assign(active.begin(), active.end());
    return;
  }
  out.reserve(all);
  is_active.assign(all, 0);
  for (uint32_t t : active) is_active[t] = 1;
  idle.clear();
  for (size_t t = 0; t < all; ++t)
    if (!is_active[t]) idle.push_back(static_cast<uint32_t>(t));
  const auto append_part = [&](std::span<const uint32_t> v, int s) {
    const int n = static_cast<int>(v.size());
    out.insert(out.end(), v.begin() + ThreadPool::home_begin(n, S, s), v.begin() + ThreadPool::home_begin(n, S, s + 1));
  };
  for (int s = 0; s < S; ++s) {
    append_part(active, s);
    append_part(idle, s);
  }
}

/// A draw's working memory, kept per thread from one draw to the next (Pipeline::draw): the clip
/// vertices, the setup's arrays, the tile order and the per-tile statistics. Allocated anew each
/// draw, the larger of these came from fresh pages (glibc maps blocks over 128 KiB afresh and
/// returns freed heap tops), and their first-touch page faults were serial time: 0.41 ms a frame
/// for the torus at 2048² on the 2-core development VM (452 tiles of statistics), against 0.32 ms
/// for its whole vertex stage, setup and binning.
template <int K>
struct DrawScratch {
  /// Uninitialised when it grows (LargeArrayAllocator): every element is written by the vertex
  /// stage, and a large mesh's pages are then first touched by the threads that transform it.
  std::vector<float, LargeArrayAllocator<float>> vdata;
  SetupStorage<K> setup;
  /// A draw set up over the pool: its assembled triangles (three vertex numbers each) and its
  /// parts' setup arrays.
  std::vector<uint32_t, LargeArrayAllocator<uint32_t>> triples;
  std::vector<SetupStorage<K>> parts;
  std::vector<FrameStats> part_stats;
  std::vector<uint32_t> tiles, idle;
  std::vector<uint8_t> is_active;
  std::vector<FrameStats> per;
  /// Kept after a draw up to this much; a larger draw's memory is given back.
  static constexpr size_t kKeepBytes = size_t(64) << 20;
  size_t capacity_bytes() const {
    size_t parts_bytes = 0;
    for (const auto& p : parts) parts_bytes += p.capacity_bytes();
    return vdata.capacity() * sizeof(float) + setup.capacity_bytes() + triples.capacity() * sizeof(uint32_t) +
           parts_bytes + (tiles.capacity() + idle.capacity()) * sizeof(uint32_t) + is_active.capacity() +
           (per.capacity() + part_stats.capacity()) * sizeof(FrameStats);
  }
  void trim() {
    if (capacity_bytes() > kKeepBytes) *this = DrawScratch{};
  }
};

template <class VP, class FP, class L, bool kDepth, bool kDump>
void raster_tiles(const TriangleSetup<VaryingLayout<VP, FP>::K>& su,
                  const RasterShared<VaryingLayout<VP, FP>::K>& sh, const typename FP::Uniforms& fu,
                  ThreadPool* pool, DrawScratch<VaryingLayout<VP, FP>::K>& scratch, FrameStats& total) {
  const int S = std::max(1, pool ? pool->threads() : 1);
  const size_t all = static_cast<size_t>(su.tiles_x()) * static_cast<size_t>(su.tiles_y());
  std::vector<uint32_t>& tiles = scratch.tiles;
  std::vector<uint8_t>& is_active = scratch.is_active;
  order_tiles(su.active_tiles(), sh.clear ? all : 0, S, is_active, scratch.idle, tiles);
  std::vector<FrameStats>& per = scratch.per;
  per.assign(tiles.size(), FrameStats{});
  auto job = [&](int j) {
    const uint32_t tile = tiles[static_cast<size_t>(j)];
    FrameStats& s = per[static_cast<size_t>(j)];
    if (sh.clear) {
      if (!is_active[tile]) {
        // A tile nothing is drawn in: it gets the clear, unless it still holds exactly these
        // values from an earlier one (the empty tiles of a repeated frame).
        if (sh.clean[tile]) {
          ++s.clear_tiles_kept;
        } else {
          clear_tile(sh, su.tiles_x(), tile);
          ++s.clear_tiles_written;
          sh.clean[tile] = 1;
        }
        return;
      }
      clear_tile(sh, su.tiles_x(), tile);
      ++s.clear_tiles_written;
    }
    sh.clean[tile] = 0;  // shaded (bytes of their own: no data race between the tile jobs)
    const TextureCounters before = thread_texture_counters();
    TileRaster<VP, FP, L, kDepth, kDump> r(sh, fu, s);
    r.run_tile(tile);
    const TextureCounters& after = thread_texture_counters();
    for (int u = 0; u < TextureCounters::kUnits; ++u) {
      s.texture_calls[u] += after.calls[u] - before.calls[u];
      s.texel_fetches[u] += after.texels[u] - before.texels[u];
    }
  };
  const int n = static_cast<int>(tiles.size());
  if (pool) pool->parallel_for(n, job);
  else
    for (int j = 0; j < n; ++j) job(j);
  for (const auto& s : per) total += s;
}

template <class VP, class FP, class L, bool kDepth>
void raster_dispatch_dump(const TriangleSetup<VaryingLayout<VP, FP>::K>& su,
                          const RasterShared<VaryingLayout<VP, FP>::K>& sh, const typename FP::Uniforms& fu,
                          ThreadPool* pool, DrawScratch<VaryingLayout<VP, FP>::K>& scratch, FrameStats& total) {
  if (sh.dump) raster_tiles<VP, FP, L, kDepth, true>(su, sh, fu, pool, scratch, total);
  else raster_tiles<VP, FP, L, kDepth, false>(su, sh, fu, pool, scratch, total);
}

template <class VP, class FP, class L>
void raster_dispatch(const TriangleSetup<VaryingLayout<VP, FP>::K>& su,
                     const RasterShared<VaryingLayout<VP, FP>::K>& sh, const typename FP::Uniforms& fu,
                     ThreadPool* pool, DrawScratch<VaryingLayout<VP, FP>::K>& scratch, FrameStats& total) {
  if (sh.depth) raster_dispatch_dump<VP, FP, L, true>(su, sh, fu, pool, scratch, total);
  else raster_dispatch_dump<VP, FP, L, false>(su, sh, fu, pool, scratch, total);
}

/// n items (vertices, triangles) in consecutive parts for the pool: parts of at least part_min
/// items (one part below that), at most 4 per thread; part p is [part_begin(p), part_begin(p + 1)).
struct Parts {
  size_t n, count;
  Parts(size_t items, size_t part_min, int threads)
      : n(items), count(std::clamp<size_t>(items / part_min, 1, 4 * static_cast<size_t>(threads))) {}
  size_t part_begin(size_t p) const { return n * p / count; }
};

}  // namespace detail

template <class VP, class FP>
void Pipeline<VP, FP>::draw(Framebuffer& fb, const RasterState& state, std::span<const VertexIn> vertices,
                            std::span<const uint32_t> indices, const typename VP::Uniforms& vu,
                            const typename FP::Uniforms& fu, const DrawOptions& options) {
  using Layout = detail::VaryingLayout<VP, FP>;
  constexpr int K = Layout::K;
  constexpr int S = 4 + K;
  FrameStats st;
  st.draws = 1;

  const double cpu0 = detail::thread_cpu_ms();
  // This thread's working memory from its previous draw (a draw never starts another draw).
  static thread_local detail::DrawScratch<K> scratch;
  // Vertex fetch + vertex program (L = float, one vertex at a time): clip position + K varyings.
  auto t0 = std::chrono::steady_clock::now();
  auto& vdata = scratch.vdata;
  vdata.resize(vertices.size() * S);  // every element written below
  const auto transform = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const auto out = VP::template main<float>(vertices[i], vu);
      Layout::extract(out, &vdata[i * S], &vdata[i * S + 4]);
    }
  };
  if (options.pool && options.pool->threads() > 1 && vertices.size() >= kParallelVertexMin) {
    const detail::Parts split(vertices.size(), kVertexPartMin, options.pool->threads());
    options.pool->parallel_for(static_cast<int>(split.count), [&](int p) {
      transform(split.part_begin(static_cast<size_t>(p)), split.part_begin(static_cast<size_t>(p) + 1));
    });
  } else {
    transform(0, vertices.size());
  }
  st.ms_vertex = detail::ms_since(t0);

  // Primitive assembly, culling, clipping, setup, binning.
  t0 = std::chrono::steady_clock::now();
  detail::TriangleSetup<K> su(fb, state, scratch.setup);
  const size_t nv = vertices.size();
  const size_t elements = indices.empty() ? nv : indices.size();  // triangles before clipping:
  const size_t triangles = state.topology == Topology::Triangles ? elements / 3 : elements;  // n/3, else <= n
  const int threads = options.pool ? options.pool->threads() : 1;
  // A triangle whose index refers past the vertex array is counted and dropped, never read.
  const auto in_range = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (a < nv && b < nv && c < nv) return true;
    ++st.triangles_in;
    ++st.triangles_bad_index;
    return false;
  };
  // A draw set up over the pool: its parts, which hold the triangles the bins point to.
  std::vector<detail::TriangleSetup<K>> parts;
  if (threads > 1 && triangles >= kParallelSetupMin) {
    // Assembly on the caller (the vertex numbers of each triangle, bad indices counted here),
    // then consecutive parts set up and collected over the pool, then merged in part order.
    auto& tri = scratch.triples;
    tri.clear();
    tri.reserve(3 * std::min<size_t>(triangles, size_t(1) << 24));
    detail::assemble(state.topology, nv, indices, [&](uint32_t a, uint32_t b, uint32_t c) {
      if (in_range(a, b, c)) tri.insert(tri.end(), {a, b, c});
    });
    const size_t n = tri.size() / 3;
    const detail::Parts split(n, kSetupPartMin, threads);
    const size_t np = split.count;
    if (scratch.parts.size() < np) scratch.parts.resize(np);
    // By reference: `scratch` named inside the job would be the pool thread's own.
    std::vector<FrameStats>& part_stats = scratch.part_stats;
    part_stats.assign(np, FrameStats{});
    parts.reserve(np);
    for (size_t p = 0; p < np; ++p) parts.emplace_back(fb, state, scratch.parts[p]);
    options.pool->parallel_for(static_cast<int>(np), [&](int p) {
      const size_t begin = split.part_begin(static_cast<size_t>(p)), end = split.part_begin(static_cast<size_t>(p) + 1);
      detail::TriangleSetup<K>& part = parts[static_cast<size_t>(p)];
      FrameStats& ps = part_stats[static_cast<size_t>(p)];
      part.reserve(end - begin);
      for (size_t i = begin; i < end; ++i)
        part.add(&vdata[tri[3 * i] * S], &vdata[tri[3 * i + 1] * S], &vdata[tri[3 * i + 2] * S], ps);
      part.collect(ps);
    });
    for (const FrameStats& ps : part_stats) st += ps;
    su.bin_parts(parts, *options.pool);
  } else {
    su.reserve(triangles);
    detail::assemble(state.topology, nv, indices, [&](uint32_t a, uint32_t b, uint32_t c) {
      if (in_range(a, b, c)) su.add(&vdata[a * S], &vdata[b * S], &vdata[c * S], st);
    });
    su.bin(st);
  }
  st.ms_setup_bin = detail::ms_since(t0);

  // Tiles in parallel.
  t0 = std::chrono::steady_clock::now();
  const bool depth = state.depth_test && fb.format().depth;  // GL: no depth buffer, no test
  // The planes as they are: a pending clear is written by the tile jobs below (every tile, the
  // empty ones too, except those that still hold it: DrawTarget::clean). A draw with no tile to
  // shade leaves the clear pending.
  const bool shade = !su.active_tiles().empty();
  const detail::DrawTarget target = shade ? detail::FramebufferDraw::take(fb) : detail::DrawTarget{};
  detail::DumpShared dump;
  detail::RasterShared<K> sh{&su, target.rgba8, target.rgba32f, depth ? target.depth : nullptr,
                             fb.width(), fb.height(), fb.pitch(), state.depth_func, state.depth_write,
                             options.dumps ? &dump : nullptr, target.clear, target.depth, target.clean,
                             options.depth_bounds, options.pixel_lanes, options.narrow_edges};
  size_t first_new = 0;
  if (options.dumps) {
    dump.d = options.dumps;
    dump.W = fb.width();
    dump.H = fb.height();
    dump.d->buffers.reserve(dump.d->buffers.size() + dump.d->requested.size() + 1);
    first_new = dump.d->buffers.size();
    for (int j = 0; j < Layout::kInputs; ++j)
      if (dump.requested(Layout::fname[j]))
        if (auto* b = dump.find_or_create(Layout::fname[j], Layout::fcomp[j]))
          dump.vars.push_back({b, Layout::offset[j], Layout::fcomp[j]});
  }
  if (shade) {
    if (options.lanes == LaneMode::Scalar)
      detail::raster_dispatch<VP, FP, cg::ScalarLanes<4>>(su, sh, fu, options.pool, scratch, st);
    else
      detail::raster_dispatch<VP, FP, cg::SimdLanes<cg::kNativeLanes>>(su, sh, fu, options.pool, scratch, st);
  }
  if (options.dumps) {
    DumpBuffers& d = *options.dumps;
    // Buffers first seen in this draw: in the order of `requested` (deterministic for any threads).
    std::stable_sort(d.buffers.begin() + static_cast<std::ptrdiff_t>(first_new), d.buffers.end(),
                     [&](const DumpBuffers::Buffer& a, const DumpBuffers::Buffer& b) {
                       auto pos = [&](const std::string& n) {
                         return std::find(d.requested.begin(), d.requested.end(), n) - d.requested.begin();
                       };
                       return pos(a.name) < pos(b.name);
                     });
    if (fb.depth() && dump.requested("depth")) {
      DumpBuffers::Buffer* db = nullptr;
      for (auto& b : d.buffers)
        if (b.name == "depth") db = &b;
      if (!db) {
        d.buffers.push_back({"depth", 1, {}});
        db = &d.buffers.back();
      }
      db->components = 1;
      db->data = fb.depth_image();
    }
  }
  st.ms_raster_shade = detail::ms_since(t0);
  scratch.trim();
  st.ms_caller_cpu = detail::thread_cpu_ms() - cpu0;
  if (options.stats) *options.stats += st;
}

template <class VP, class FP>
Explanation Pipeline<VP, FP>::explain(const RasterState& state, const Framebuffer& fb) {
  return explain(state, fb, LaneMode::Simd);
}

template <class VP, class FP>
Explanation Pipeline<VP, FP>::explain(const RasterState& state, const Framebuffer& fb, LaneMode lanes) {
  using Layout = detail::VaryingLayout<VP, FP>;
  Explanation e;
  const bool depth = state.depth_test && fb.format().depth;
  const std::string size = std::to_string(fb.width()) + "x" + std::to_string(fb.height());
  e.stages.push_back("vertex fetch");
  e.stages.push_back("vertex program (1 vertex per call; over the pool from " + std::to_string(kParallelVertexMin) +
                     " vertices)");
  e.stages.push_back(std::string("primitive assembly (") + detail::to_string(state.topology) + ")");
  if (state.cull != CullFace::None)
    e.stages.push_back(std::string("face culling (") + detail::to_string(state.cull) + ", front " +
                       (state.front == FrontFace::CCW ? "ccw" : "cw") + ")");
  e.stages.push_back("clipping (near, far, guard band +-16384 px)");
  e.stages.push_back("perspective divide and viewport");
  e.stages.push_back("fixed-point setup (8 sub-pixel bits, top-left fill rule)");
  e.stages.push_back("binning (64x64 tiles; clipping, setup and binning over the pool from " +
                     std::to_string(kParallelSetupMin) + " triangles)");
  e.stages.push_back("rasterization (16x16 and 4x4 blocks, 2x2 quads)");
  if (depth)
    e.stages.push_back(std::string("early depth test (") + detail::to_string(state.depth_func) +
                       (state.depth_write ? ", write on)" : ", write off)"));
  if (depth && (state.depth_func == CompareFunc::Less || state.depth_func == CompareFunc::LEqual))
    e.stages.push_back("depth bounds per 16x16 block (a triangle wholly behind the stored depths skips the block)");
  if (Layout::K > 0) e.stages.push_back("perspective-correct interpolation");
  if constexpr (detail::pixel_lanes_possible<VP, FP, cg::SimdLanes<cg::kNativeLanes>, false>()) {
    if (lanes == LaneMode::Simd)
      e.stages.push_back("batches of single pixels for partly live 4x4 blocks (no helper lanes; tex2D's level of "
                         "detail from " + std::string(FP::kLodInput) +
                         "'s quad differences; when no cube lookup takes a level of detail)");
  }
  e.stages.push_back("fragment program");
  e.stages.push_back(fb.format().float_color ? "colour write (RGBA8 and RGBA32F)" : "colour write (RGBA8)");
  for (int j = 0; j < Layout::kInputs; ++j)
    e.varyings.push_back(std::string(Layout::fname[j]) + " (" + cg::semantic_name(Layout::fsem[j]) + ", " +
                         std::to_string(Layout::fcomp[j]) + (Layout::fcomp[j] == 1 ? " float)" : " floats)"));
  e.interpolated_floats = Layout::K;
  e.buffers.push_back("color RGBA8 " + size);
  if (fb.format().float_color) e.buffers.push_back("color RGBA32F " + size);
  if (fb.format().depth) e.buffers.push_back("depth D32F " + size + (depth ? "" : " (test off)"));
  e.lane_width = lanes == LaneMode::Scalar ? 4 : cg::kNativeLanes;
  e.lanes = lanes == LaneMode::Scalar ? "Scalar (4 lanes, reference)"
                                      : "Simd (" + std::to_string(cg::kNativeLanes) + " lanes)";
  return e;
}

}  // namespace cgp
