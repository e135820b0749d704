// Tile rasterization and shading: one 64x64 tile, its binned triangles in submission order.
//
// Per triangle: 16x16 blocks are rejected / accepted / split with the edge functions at their
// corner pixel centres; split blocks go to 4x4 blocks (reject / accept / per-pixel 16-bit mask);
// fully covered blocks skip per-pixel edge tests. A 4x4 block is four 2x2 quads. With a depth
// test, depth is tested and written per 4x4 block before shading (the programs write no depth and
// never discard, so early depth gives the same image as late depth) and quads with no passing
// pixel are not shaded. Quads with a live pixel are packed into batches of N lanes (N/4 quads)
// for the fragment program; a batch is flushed when full and at the end of each triangle, so
// triangles stay ordered. Quad packing never changes a value: everything a lane computes depends
// only on its own quad.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "color.h"
#include "pipeline.h"
#include "setup.h"
#include "varyings.h"

namespace cgp::detail {

// ---- dumps -------------------------------------------------------------------------------------
/// Per-draw dump state shared by the tile jobs. Buffers are created under the mutex (dump mode
/// only); `buffers` is reserved up front so Buffer pointers stay valid while tiles write pixels.
struct DumpShared {
  DumpBuffers* d = nullptr;
  int W = 0, H = 0;
  std::mutex m;
  struct Var {
    DumpBuffers::Buffer* buf;
    int offset, comps;
  };
  std::vector<Var> vars;  // requested fragment inputs

  bool requested(const char* name) const {
    return std::find(d->requested.begin(), d->requested.end(), name) != d->requested.end();
  }
  /// The buffer for a requested name (created on first use), or null when not requested or
  /// already holding another component count.
  DumpBuffers::Buffer* find_or_create(const char* name, int comps) {
    std::lock_guard<std::mutex> lock(m);
    for (auto& b : d->buffers)
      if (b.name == name) return b.components == comps ? &b : nullptr;
    if (!requested(name) || std::string(name) == "depth") return nullptr;
    DumpBuffers::Buffer b;
    b.name = name;
    b.components = comps;
    b.data.assign(static_cast<size_t>(W) * H * comps, 0.0f);
    d->buffers.push_back(std::move(b));
    return &d->buffers.back();
  }
};

struct NullCtx {
  template <class V>
  void record(const char*, const V&) {}
};

template <class V> struct record_components { static constexpr int value = V::components; };
template <> struct record_components<float> { static constexpr int value = 1; };
template <int N> struct record_components<cg::ScalarLanes<N>> { static constexpr int value = 1; };
template <int N> struct record_components<cg::SimdLanes<N>> { static constexpr int value = 1; };

/// The dump-capable context: ctx.record() keeps lane values until the batch is written.
template <class L>
class DumpCtx {
 public:
  static constexpr int N = cg::lanes_v<L>;
  explicit DumpCtx(DumpShared* s) : sh_(s) {}

  template <class V>
  void record(const char* name, const V& value) {
    constexpr int comps = record_components<V>::value;
    DumpBuffers::Buffer* b = lookup(name, comps);
    if (!b || nrec_ == kMaxRecords) return;
    Rec& r = recs_[nrec_++];
    r.buf = b;
    r.comps = comps;
    if constexpr (std::is_same_v<V, L>) {
      cg::store_lanes(value, r.v[0]);
    } else {
      for (int c = 0; c < comps; ++c) cg::store_lanes(value[c], r.v[c]);
    }
  }
  void begin_batch() { nrec_ = 0; }
  void write(int lane, size_t pixel) const {
    for (int k = 0; k < nrec_; ++k) {
      const Rec& r = recs_[k];
      for (int c = 0; c < r.comps; ++c) r.buf->data[pixel * r.comps + c] = r.v[c][lane];
    }
  }

 private:
  static constexpr int kMaxRecords = 16;
  struct Rec {
    DumpBuffers::Buffer* buf;
    int comps;
    alignas(64) float v[4][N];
  };
  DumpBuffers::Buffer* lookup(const char* name, int comps) {
    for (const auto& e : cache_)
      if (e.key == name || std::strcmp(e.key, name) == 0) return e.comps == comps ? e.buf : nullptr;
    DumpBuffers::Buffer* b = sh_->find_or_create(name, comps);
    cache_.push_back({name, comps, b});
    return b;
  }
  struct Entry {
    const char* key;
    int comps;
    DumpBuffers::Buffer* buf;
  };
  DumpShared* sh_;
  std::vector<Entry> cache_;
  Rec recs_[kMaxRecords];
  int nrec_ = 0;
};

// ---- the tile rasterizer -----------------------------------------------------------------------
template <int K>
struct RasterShared {
  const TriangleSetup<K>* setup;
  uint8_t* rgba8;
  float* rgba32f;
  float* depth;
  int W, H;
  CompareFunc func;
  bool depth_write;
  DumpShared* dump;
};

template <class VP, class FP, class L, bool kDepth, bool kDump>
class TileRaster {
  using Layout = VaryingLayout<VP, FP>;
  static constexpr int K = Layout::K;
  static constexpr int N = cg::lanes_v<L>;
  static constexpr int Q = N / 4;
  static_assert(N % 4 == 0, "fragment batches are whole 2x2 quads");
  using Ctx = std::conditional_t<kDump, DumpCtx<L>, NullCtx>;
  using Tri = SetupTri<K>;

 public:
  TileRaster(const RasterShared<K>& sh, const typename FP::Uniforms& fu, FrameStats& st)
      : sh_(sh), fu_(fu), st_(st), ctx_(make_ctx(sh)) {}

  void run_tile(uint32_t tile) {
    const TriangleSetup<K>& su = *sh_.setup;
    const Scissor& sc = su.scissor();
    const int tx = static_cast<int>(tile % static_cast<uint32_t>(su.tiles_x()));
    const int ty = static_cast<int>(tile / static_cast<uint32_t>(su.tiles_x()));
    const int TX0 = std::max(tx * kTileSize, sc.x0), TX1 = std::min(tx * kTileSize + kTileSize, sc.x1) - 1;
    const int TY0 = std::max(ty * kTileSize, sc.y0), TY1 = std::min(ty * kTileSize + kTileSize, sc.y1) - 1;
    for (const uint32_t* it = su.bin_begin(tile); it != su.bin_end(tile); ++it) {
      t_ = &su.tris()[*it];
      const Tri& t = *t_;
      rx0_ = std::max(t.x0, TX0);
      rx1_ = std::min(t.x1, TX1);
      ry0_ = std::max(t.y0, TY0);
      ry1_ = std::min(t.y1, TY1);
      if (rx0_ > rx1_ || ry0_ > ry1_) {
        ++st_.tiles_empty;
        continue;
      }
      for (int e = 0; e < 3; ++e)
        for (int k = 0; k < 16; ++k) off_[e][k] = t.A[e] * (k & 3) + t.B[e] * (k >> 2);
      const bool region_is_tile = rx0_ == TX0 && rx1_ == TX1 && ry0_ == TY0 && ry1_ == TY1;
      const bool full_tile = region_is_tile && accepted(rx0_, ry0_, rx1_ - rx0_, ry1_ - ry0_);
      live_any_ = false;
      for (int by = ry0_ & ~15; by <= ry1_; by += 16)
        for (int bx = rx0_ & ~15; bx <= rx1_; bx += 16) block16(bx, by, full_tile);
      flush();
      if (full_tile) ++st_.tiles_full;
      else if (live_any_) ++st_.tiles_partial;
      else ++st_.tiles_empty;
    }
  }

 private:
  static Ctx make_ctx(const RasterShared<K>& sh) {
    if constexpr (kDump) return Ctx(sh.dump);
    else return Ctx{};
  }

  int64_t edge_at(int e, int x, int y) const { return t_->A[e] * x + t_->B[e] * y + t_->C[e]; }
  /// Every pixel centre of [x, x+dw] x [y, y+dh] inside all edges.
  bool accepted(int x, int y, int dw, int dh) const {
    for (int e = 0; e < 3; ++e)
      if (edge_at(e, x, y) + std::min<int64_t>(t_->A[e], 0) * dw + std::min<int64_t>(t_->B[e], 0) * dh < 0)
        return false;
    return true;
  }
  /// Every pixel centre of the rectangle outside one edge.
  bool rejected(int x, int y, int dw, int dh) const {
    for (int e = 0; e < 3; ++e)
      if (edge_at(e, x, y) + std::max<int64_t>(t_->A[e], 0) * dw + std::max<int64_t>(t_->B[e], 0) * dh < 0)
        return true;
    return false;
  }
  /// Pixels of the 4x4 block at (x, y) inside the region (bounding box within tile and scissor).
  unsigned region_mask(int x, int y) const {
    unsigned cols = 0, m = 0;
    for (int i = 0; i < 4; ++i)
      if (x + i >= rx0_ && x + i <= rx1_) cols |= 1u << i;
    for (int j = 0; j < 4; ++j)
      if (y + j >= ry0_ && y + j <= ry1_) m |= cols << (4 * j);
    return m;
  }

  void block16(int bx, int by, bool full_tile) {
    const bool inside = bx >= rx0_ && bx + 15 <= rx1_ && by >= ry0_ && by + 15 <= ry1_;
    if (inside && (full_tile || accepted(bx, by, 15, 15))) {
      ++st_.blocks16_full;
      st_.blocks4_full += 16;
      for (int y = by; y < by + 16; y += 4)
        for (int x = bx; x < bx + 16; x += 4) block4(x, y, 0xFFFFu);
      return;
    }
    if (!full_tile && rejected(bx, by, 15, 15)) {
      ++st_.blocks16_empty;
      return;
    }
    ++st_.blocks16_partial;
    for (int y = by; y < by + 16; y += 4) {
      if (y + 3 < ry0_ || y > ry1_) continue;
      for (int x = bx; x < bx + 16; x += 4) {
        if (x + 3 < rx0_ || x > rx1_) continue;
        unsigned mask = region_mask(x, y);
        if (!full_tile) {
          if (rejected(x, y, 3, 3)) {
            ++st_.blocks4_empty;
            continue;
          }
          if (!accepted(x, y, 3, 3)) mask &= pixel_mask(x, y);
        }
        if (mask == 0) {
          ++st_.blocks4_empty;
          continue;
        }
        if (mask == 0xFFFFu) ++st_.blocks4_full;
        else ++st_.blocks4_partial;
        block4(x, y, mask);
      }
    }
  }

  unsigned pixel_mask(int x, int y) const {
    const int64_t e0 = edge_at(0, x, y), e1 = edge_at(1, x, y), e2 = edge_at(2, x, y);
    unsigned m = 0;
    for (int k = 0; k < 16; ++k) {
      const bool in = (e0 + off_[0][k] >= 0) & (e1 + off_[1][k] >= 0) & (e2 + off_[2][k] >= 0);
      m |= static_cast<unsigned>(in) << k;
    }
    return m;
  }

  // Barycentric weights of pixel (x, y): b_k = float(E_k(x, y) + bias_k) * inv2A, from the exact
  // (unbiased) int64 edge values; the depth and the interpolation loops both compute exactly this.
  float depth_of(float b1, float b2) const {
    const Tri& t = *t_;
    const float z = t.z0 + b1 * t.dz1 + b2 * t.dz2;
    return std::clamp(z, sh_.setup->zlo(), sh_.setup->zhi());
  }

  template <class Cmp>
  unsigned depth_block(int x, int y, unsigned mask, Cmp cmp) {
    const Tri& t = *t_;
    const int64_t e1 = edge_at(1, x, y) + t.bias[1], e2 = edge_at(2, x, y) + t.bias[2];
    unsigned pass = 0;
    for (int j = 0; j < 4; ++j) {
      if (!((mask >> (4 * j)) & 0xFu)) continue;
      float* row = sh_.depth + static_cast<size_t>(y + j) * sh_.W + x;
      alignas(16) float z[4];
      for (int i = 0; i < 4; ++i) {  // b1, b2 as above, then depth_of()
        const float b1 = static_cast<float>(e1 + t.A[1] * i + t.B[1] * j) * t.inv2A;
        const float b2 = static_cast<float>(e2 + t.A[2] * i + t.B[2] * j) * t.inv2A;
        z[i] = depth_of(b1, b2);
      }
      for (int i = 0; i < 4; ++i) {
        const int k = 4 * j + i;
        if (((mask >> k) & 1u) && cmp(z[i], row[i])) {
          pass |= 1u << k;
          if (sh_.depth_write) row[i] = z[i];
        }
      }
    }
    return pass;
  }

  unsigned depth_test(int x, int y, unsigned mask) {
    switch (sh_.func) {
      case CompareFunc::Never: return 0;
      case CompareFunc::Less: return depth_block(x, y, mask, [](float z, float d) { return z < d; });
      case CompareFunc::Equal: return depth_block(x, y, mask, [](float z, float d) { return z == d; });
      case CompareFunc::LEqual: return depth_block(x, y, mask, [](float z, float d) { return z <= d; });
      case CompareFunc::Greater: return depth_block(x, y, mask, [](float z, float d) { return z > d; });
      case CompareFunc::NotEqual: return depth_block(x, y, mask, [](float z, float d) { return z != d; });
      case CompareFunc::GEqual: return depth_block(x, y, mask, [](float z, float d) { return z >= d; });
      case CompareFunc::Always: break;
    }
    return depth_block(x, y, mask, [](float, float) { return true; });
  }

  static unsigned quad_bits(unsigned m, int qx, int qy) {
    return ((m >> (qy * 4 + qx)) & 3u) | (((m >> ((qy + 1) * 4 + qx)) & 3u) << 2);
  }

  void block4(int x, int y, unsigned mask) {
    unsigned live = mask;
    if constexpr (kDepth) {
      live = depth_test(x, y, mask);
      if (!live) return;
    }
    live_any_ = true;
    for (int q = 0; q < 4; ++q) {
      const int ox = (q & 1) * 2, oy = (q >> 1) * 2;
      const unsigned l = quad_bits(live, ox, oy);
      if (!l) continue;
      qx_[nq_] = x + ox;
      qy_[nq_] = y + oy;
      cov_[nq_] = quad_bits(mask, ox, oy);
      live_[nq_] = l;
      if (++nq_ == Q) flush();
    }
  }

  /// Shade the batched quads and write their live pixels.
  void flush() {
    if (nq_ == 0) return;
    const Tri& t = *t_;
    if constexpr (Q > 1) {
      for (int q = nq_; q < Q; ++q) {  // pad with copies of quad 0 (never written)
        qx_[q] = qx_[0];
        qy_[q] = qy_[0];
        cov_[q] = live_[q] = 0;
      }
    }
    alignas(64) float soa[(K > 0 ? K : 1) * N];
    if constexpr (K == 0) soa[0] = 0.0f;
    if constexpr (K > 0) {
      // Exact edge values per lane: per quad one evaluation, then +A, +B, +A+B for its pixels.
      alignas(64) int64_t e[3][N];
      for (int k = 0; k < 3; ++k) {
        const int64_t A = t.A[k], B = t.B[k], C = t.C[k] + t.bias[k];
        for (int q = 0; q < Q; ++q) {
          const int64_t base = A * qx_[q] + B * qy_[q] + C;
          e[k][4 * q + 0] = base;
          e[k][4 * q + 1] = base + A;
          e[k][4 * q + 2] = base + B;
          e[k][4 * q + 3] = base + A + B;
        }
      }
      alignas(64) float b1[N], b2[N], r[N];
      for (int i = 0; i < N; ++i) {  // b_k as above
        const float b0 = static_cast<float>(e[0][i]) * t.inv2A;
        b1[i] = static_cast<float>(e[1][i]) * t.inv2A;
        b2[i] = static_cast<float>(e[2][i]) * t.inv2A;
        r[i] = 1.0f / (b0 * t.iw0 + b1[i] * t.iw1 + b2[i] * t.iw2);
      }
      for (int f = 0; f < K; ++f)
        for (int i = 0; i < N; ++i) soa[f * N + i] = t.a0[f] + (b1[i] * t.d1[f] + b2[i] * t.d2[f]) * r[i];
    }
    typename FP::template Input<L> in;
    Layout::template fill_input<L>(in, soa);
    if constexpr (kDump) ctx_.begin_batch();
    const cg::float4_t<L> c = FP::template main<L, Ctx>(in, fu_, ctx_);
    alignas(64) float col[4][N];
    for (int k = 0; k < 4; ++k) cg::store_lanes(c[k], col[k]);
    alignas(64) uint32_t packed[N];  // RGBA8, little-endian byte order r, g, b, a
    for (int i = 0; i < N; ++i)
      packed[i] = static_cast<uint32_t>(to_unorm8(col[0][i])) | static_cast<uint32_t>(to_unorm8(col[1][i])) << 8 |
                  static_cast<uint32_t>(to_unorm8(col[2][i])) << 16 | static_cast<uint32_t>(to_unorm8(col[3][i])) << 24;

    for (int q = 0; q < nq_; ++q) {
      const int nc = std::popcount(cov_[q]);
      ++st_.quads;
      st_.fragments_shaded += static_cast<uint64_t>(nc);
      st_.helper_lanes += static_cast<uint64_t>(4 - nc);
      st_.fragments_passed_depth += static_cast<uint64_t>(std::popcount(live_[q]));
      const size_t p0 = static_cast<size_t>(qy_[q]) * sh_.W + static_cast<size_t>(qx_[q]);
      if (live_[q] == 0xFu && !sh_.rgba32f && !kDump) {  // whole quad: two 8-byte row writes
        std::memcpy(sh_.rgba8 + p0 * 4, &packed[q * 4], 8);
        std::memcpy(sh_.rgba8 + (p0 + sh_.W) * 4, &packed[q * 4 + 2], 8);
        continue;
      }
      for (int l = 0; l < 4; ++l) {
        if (!((live_[q] >> l) & 1u)) continue;
        const int i = q * 4 + l;
        const size_t p = p0 + static_cast<size_t>(l >> 1) * sh_.W + static_cast<size_t>(l & 1);
        std::memcpy(sh_.rgba8 + p * 4, &packed[i], 4);
        if (sh_.rgba32f) {
          float* f = sh_.rgba32f + p * 4;
          for (int k = 0; k < 4; ++k) f[k] = col[k][i];
        }
        if constexpr (kDump) {
          for (const auto& v : sh_.dump->vars)
            for (int k = 0; k < v.comps; ++k) v.buf->data[p * v.comps + k] = soa[(v.offset + k) * N + i];
          ctx_.write(i, p);
        }
      }
    }
    nq_ = 0;
  }

  const RasterShared<K>& sh_;
  const typename FP::Uniforms& fu_;
  FrameStats& st_;
  Ctx ctx_;
  const Tri* t_ = nullptr;
  int rx0_ = 0, rx1_ = -1, ry0_ = 0, ry1_ = -1;
  bool live_any_ = false;
  int64_t off_[3][16];
  int nq_ = 0;
  int qx_[Q], qy_[Q];
  unsigned cov_[Q], live_[Q];
};

}  // namespace cgp::detail
