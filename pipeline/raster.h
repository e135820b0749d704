// Tile rasterization and shading: one 64x64 tile, its binned triangles in submission order.
//
// Per triangle: 16x16 blocks are rejected / accepted / split with the edge functions at their
// corner pixel centres; split blocks go to 4x4 blocks (reject / accept / per-pixel 16-bit mask);
// fully covered blocks skip per-pixel edge tests. A 4x4 block is four 2x2 quads. With a depth
// test, depth is tested and written per 4x4 block before shading (the programs write no depth and
// never discard, so early depth gives the same image as late depth) and quads with no passing
// pixel are not shaded; with a Less or LEqual test, a 16x16 block that the triangle lies wholly
// behind (by a bound of the depths stored in it) is skipped before any of that. Quads with a
// live pixel are packed into batches of N lanes (N/4 quads) for the fragment program, in
// rasterization order; a batch is flushed when full and at the end of the tile, and may hold
// quads of several triangles: the quads are written in batch order, so a later triangle's pixel
// still lands after an earlier one's, and the depth test (done before batching) has already seen
// the earlier triangle's depth. With 16 lanes, a 4x4 block whose four quads are live is a batch
// of its own, shaded at once (the packed batch waits, unless it holds a quad of that block: it is
// then shaded first). Quad packing never changes a value: everything a lane computes depends
// only on its own quad.
//
// Batches of single pixels (16 lanes with AVX-512, for fragment programs that declare kLodInput
// and whose pixel_lanes(uniforms) holds): a block whose 16 pixels are all live is a batch of its
// own as above, and the live pixels of every other block are appended, in rasterization order,
// to a batch of single pixels, each with its quad's differences of kLodInput (computed from the
// whole quad's interpolated values before the pixel is packed). tex2D at that input takes its
// level of detail from them (cg::PixelLanes), with the operations it would perform on the quad, so
// the helper lanes need not be shaded and the image is the same. The counters still count the
// quads. The same ordering rule holds: a block shaded at once first flushes the batch of single
// pixels if a pixel of that block waits in it.
//
// Fast paths (the same arithmetic as the plain loops kept for builds without AVX-512, so images
// are bit-identical whichever path or lane mode runs): a 4x4 block's barycentrics come from one
// exact int64 edge evaluation at its corner plus per-triangle int64 lane offsets, converted to
// float 16 lanes at once; depth, perspective divide (one exact division per lane) and the K
// varyings are 16-wide; a block whose four quads are live is interpolated straight into the
// batch, and a block with every pixel live is written as four 16-byte rows; 4x4-block
// reject/accept inside a split 16x16 block and the per-pixel masks are 16-wide int64 compares.
// Where a triangle's edge coefficients are below 2^25 and a block's edge value lies within
// ±2^30 (small triangles), the masks and barycentrics take the same integers in 32-bit lanes
// (one vector instead of two; the same conversion to float): DrawOptions::narrow_edges.
// Counters are kept per tile and added once (no cache line shared between threads).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
#include <immintrin.h>
#define CGP_RASTER_AVX512 1
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// [[gnu::flatten]] for the batch loop, except under the sanitizers (instrumented and flattened,
// the render-pair files take far longer to compile; inlining changes no result).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CGP_FLATTEN
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define CGP_FLATTEN
#endif
#endif
#ifndef CGP_FLATTEN
#define CGP_FLATTEN [[gnu::flatten]]
#endif

namespace cgp::detail {
#if CGP_RASTER_AVX512
// The zero-masked forms with an all-ones mask are the plain instructions; GCC 12's unmasked
// intrinsics pass _mm512_undefined_*() and trip -Werror=uninitialized when inlined (PR105593).
inline constexpr __mmask16 kAll = 0xFFFF;
#endif
}  // namespace cgp::detail
#include <concepts>
#include <mutex>
#include <string>
#include <string_view>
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
  float* depth;  ///< null without a depth test
  int W, H;
  int pitch;  ///< Framebuffer::pitch(): pixel (x, y) of a plane at y * pitch + x
  CompareFunc func;
  bool depth_write;
  DumpShared* dump;
  /// A pending clear that every tile writes before it is shaded (null: none), and the depth
  /// plane it clears (also without a depth test).
  const ClearValue* clear = nullptr;
  float* depth_plane = nullptr;
  /// The framebuffer's per-tile clear state (DrawTarget::clean): 0 for a tile shaded, 1 for one
  /// cleared; with a pending clear, a tile that is clean and not shaded is left as it is.
  uint8_t* clean = nullptr;
  bool depth_bounds = true;  ///< DrawOptions::depth_bounds
  bool pixel_lanes = true;   ///< DrawOptions::pixel_lanes
  bool narrow_edges = true;  ///< DrawOptions::narrow_edges
};

/// Fragment programs that declare kLodInput: the only quad neighbours they read are those of
/// tex2D's level of detail at that input itself, and pixel_lanes(uniforms) says whether their
/// other lookups read none (cube maps without a level of detail).
template <class FP>
concept DeclaresLodInput = requires(const typename FP::Uniforms& u) {
  { FP::kLodInput } -> std::convertible_to<std::string_view>;
  { FP::pixel_lanes(u) } -> std::convertible_to<bool>;
};

/// Whether the tile rasterizer can pack the live pixels of partly live 4x4 blocks into batches of
/// single pixels for this program pair and lane type (16 lanes with AVX-512, not dumping).
template <class VP, class FP, class L, bool kDump>
constexpr bool pixel_lanes_possible() {
#if CGP_RASTER_AVX512
  if constexpr (DeclaresLodInput<FP>) {
    using Layout = VaryingLayout<VP, FP>;
    constexpr int j = Layout::input_index(FP::kLodInput);
    static_assert(j >= 0 && Layout::fcomp[j < 0 ? 0 : j] == 2, "cgpipe: kLodInput must name a float2 input");
    return std::is_same_v<L, cg::SimdLanes<16>> && !kDump;
  }
#endif
  return false;
}

/// Row-major 4x4 mask (bit 4*y + x) -> quad-lane order (bit 4*q + l, q = 2*qy + qx, l = 2*ly +
/// lx). Pixel (x, y) = (2*qx + lx, 2*qy + ly) is bit 8*qy + 4*ly + 2*qx + lx in the one and
/// 8*qy + 4*qx + 2*ly + lx in the other: bits 1 and 2 of the bit number swap places, so the bits
/// numbered 2, 3, 10, 11 move up by 2 and those numbered 4, 5, 12, 13 down by 2.
constexpr unsigned to_quad_order(unsigned m) {
  return (m & 0xC3C3u) | ((m & 0x0C0Cu) << 2) | ((m & 0x3030u) >> 2);
}
/// A bit permutation is known by where it sends each single bit.
constexpr bool quad_order_moves_each_pixel_to_its_lane() {
  for (unsigned i = 0; i < 16; ++i) {
    const unsigned x = i & 3, y = i >> 2;
    const unsigned lane = 4 * (2 * (y >> 1) + (x >> 1)) + 2 * (y & 1) + (x & 1);
    if (to_quad_order(1u << i) != 1u << lane) return false;
  }
  return true;
}
static_assert(quad_order_moves_each_pixel_to_its_lane());

template <class VP, class FP, class L, bool kDepth, bool kDump>
class TileRaster {
  using Layout = VaryingLayout<VP, FP>;
  static constexpr int K = Layout::K;
  static constexpr int N = cg::lanes_v<L>;
  static constexpr int Q = N / 4;
  static_assert(N % 4 == 0, "fragment batches are whole 2x2 quads");
  using Ctx = std::conditional_t<kDump, DumpCtx<L>, NullCtx>;
  using Tri = SetupTri<K>;
  static constexpr bool kPixelLanes = pixel_lanes_possible<VP, FP, L, kDump>();
  static constexpr int kLodIndex = [] {
    if constexpr (kPixelLanes) return Layout::input_index(FP::kLodInput);
    else return 0;
  }();

  /// Live pixels of partly live 4x4 blocks, one per lane, in rasterization order (kPixelLanes):
  /// their K varyings, then the four quad differences of kLodInput (cg::PixelLanes), row r at
  /// soa[r * kCap + lane]. An append of up to 16 lanes starts below N, hence 2N lanes a row.
  struct PixelBatch {
    static constexpr int kRows = K + 4;
    static constexpr int kCap = 2 * N;
    alignas(64) float soa[kRows * kCap] = {};
    alignas(64) int32_t px[kCap] = {}, py[kCap] = {};
    int n = 0;
  };

  /// Up to Q quads for one call of the fragment program, in the order they are written.
  struct Batch {
    alignas(64) float soa[(K > 0 ? K : 1) * N] = {};  // varyings, soa[f * N + lane]
    int qx[Q], qy[Q];                                 // each quad's top-left pixel
    unsigned cov[Q], live[Q];                         // covered / depth-passing lanes, bit l
    int nq = 0;
    bool full_block = false;  // exactly one 4x4 block with every pixel live
    /// Appends quad q of the 4x4 block at (x, y), its coverage and live lanes from the block's
    /// quad-lane masks.
    void add_quad(int x, int y, int q, unsigned block_cov, unsigned block_live) {
      qx[nq] = x + (q & 1) * 2;
      qy[nq] = y + (q >> 1) * 2;
      cov[nq] = (block_cov >> (4 * q)) & 0xFu;
      live[nq] = (block_live >> (4 * q)) & 0xFu;
      ++nq;
    }
    /// Whether a quad of the 4x4 block at (x, y) (both multiples of 4) waits here.
    bool holds_quad_in(int x, int y) const {
      for (int q = 0; q < nq; ++q)
        if ((qx[q] & ~3) == x && (qy[q] & ~3) == y) return true;
      return false;
    }
  };

 public:
  TileRaster(const RasterShared<K>& sh, const typename FP::Uniforms& fu, FrameStats& st)
      : sh_(sh), fu_(fu), out_(st), ctx_(make_ctx(sh)), pitch_(sh.pitch) {
#if CGP_RASTER_AVX512
    if constexpr (kPixelLanes) pixels_ = sh.pixel_lanes && FP::pixel_lanes(fu);
#endif
  }

  void run_tile(uint32_t tile) {
    const TriangleSetup<K>& su = *sh_.setup;
    const Scissor& sc = su.scissor();
    const int tx = static_cast<int>(tile % static_cast<uint32_t>(su.tiles_x()));
    const int ty = static_cast<int>(tile / static_cast<uint32_t>(su.tiles_x()));
    const int TX0 = std::max(tx * kTileSize, sc.x0), TX1 = std::min(tx * kTileSize + kTileSize, sc.x1) - 1;
    const int TY0 = std::max(ty * kTileSize, sc.y0), TY1 = std::min(ty * kTileSize + kTileSize, sc.y1) - 1;
    if constexpr (kDepth) {
      bounds_ = sh_.depth_bounds && (sh_.func == CompareFunc::Less || sh_.func == CompareFunc::LEqual);
      // A tile whose pending clear its job has just written holds the clear depth; otherwise the
      // bounds are read from the depth plane when first needed.
      std::fill_n(zmax16_, 16, sh_.clear ? sh_.clear->depth : std::numeric_limits<float>::infinity());
      zstale_ = sh_.clear ? 0u : 0xFFFFu;
    }
    for (const Tri* const* it = su.bin_begin(tile); it != su.bin_end(tile); ++it) {
      t_ = *it;
      const Tri& t = *t_;
      rx0_ = std::max(t.x0, TX0);
      rx1_ = std::min(t.x1, TX1);
      ry0_ = std::max(t.y0, TY0);
      ry1_ = std::min(t.y1, TY1);
      if (rx0_ > rx1_ || ry0_ > ry1_) {
        ++st_.tiles_empty;
        continue;
      }
      prepare_triangle();
      const bool region_is_tile = rx0_ == TX0 && rx1_ == TX1 && ry0_ == TY0 && ry1_ == TY1;
      const bool full_tile = region_is_tile && accepted(rx0_, ry0_, rx1_ - rx0_, ry1_ - ry0_);
      live_any_ = false;
      for (int by = ry0_ & ~15; by <= ry1_; by += 16)
        for (int bx = rx0_ & ~15; bx <= rx1_; bx += 16) block16(bx, by, full_tile);
      if (full_tile) ++st_.tiles_full;
      else if (live_any_) ++st_.tiles_partial;
      else ++st_.tiles_empty;
    }
    flush(part_);  // the tile's last quads (a batch may hold quads of several triangles)
#if CGP_RASTER_AVX512
    if constexpr (kPixelLanes) flush_pixels(pix_);
#endif
    out_ += st_;  // counted locally: no cache line shared with other threads' tiles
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
  /// Bits lo … hi of a 4-bit field (none when lo > hi); lo >= 0, hi <= 3.
  static unsigned bit_range(int lo, int hi) {
    return lo > hi ? 0u : (0xFu >> (3 - hi)) & (0xFu << lo) & 0xFu;
  }
  /// Pixels of the 4x4 block at (x, y) inside the region (bounding box within tile and scissor):
  /// its columns x + i and rows y + j inside the region, bit 4*j + i.
  unsigned region_mask(int x, int y) const {
    const unsigned cols = bit_range(std::max(0, rx0_ - x), std::min(3, rx1_ - x));
    const unsigned rows = bit_range(std::max(0, ry0_ - y), std::min(3, ry1_ - y));
    // Row j of the result is cols when bit j of rows is set.
    const unsigned row_nibbles = (rows & 1u) * 0x000Fu | ((rows >> 1) & 1u) * 0x00F0u |
                                 ((rows >> 2) & 1u) * 0x0F00u | ((rows >> 3) & 1u) * 0xF000u;
    return (cols * 0x1111u) & row_nibbles;
  }

  void block16(int bx, int by, bool full_tile) {
    const bool inside = bx >= rx0_ && bx + 15 <= rx1_ && by >= ry0_ && by + 15 <= ry1_;
    const bool full = inside && (full_tile || accepted(bx, by, 15, 15));
    if (!full && !full_tile && rejected(bx, by, 15, 15)) {
      ++st_.blocks16_empty;
      return;
    }
    if (behind_stored_depth(bx, by)) {
      ++st_.blocks16_hidden;
      return;
    }
    if (full) {
      ++st_.blocks16_full;
      st_.blocks4_full += 16;
      for (int y = by; y < by + 16; y += 4)
        for (int x = bx; x < bx + 16; x += 4) block4(x, y, 0xFFFFu);
      return;
    }
    ++st_.blocks16_partial;
    unsigned rej = 0, acc = 0xFFFFu;  // per 4x4 block k = 4*j + i: rejected(), accepted()
    if (!full_tile) classify4(bx, by, rej, acc);
    // The 4x4 blocks that meet the region (the 4x4 block at (bx + 4i, by + 4j) is bit 4*j + i:
    // the same bit layout as region_mask's pixels, one level up), in row-major order as before.
    const unsigned meet = region_mask4(bx, by);
    st_.blocks4_empty += static_cast<uint64_t>(std::popcount(meet & rej));
    for (unsigned left = meet & ~rej; left != 0; left &= left - 1) {
      const int k = std::countr_zero(left);
      const int x = bx + 4 * (k & 3), y = by + 4 * (k >> 2);
      unsigned mask = region_mask(x, y);
      if (!((acc >> k) & 1u)) mask &= pixel_mask(x, y);
      if (mask == 0) {
        ++st_.blocks4_empty;
        continue;
      }
      if (mask == 0xFFFFu) ++st_.blocks4_full;
      else ++st_.blocks4_partial;
      block4(x, y, mask);
    }
  }

  // ---- depth bounds per 16x16 block (Less / LEqual) ----
  // Each 16x16 block of the tile keeps an upper bound of the depths stored in it (zmax16_), and a
  // triangle whose depth over the whole block is at least that (Less) or above it (LEqual) fails
  // the test at every pixel: the block is skipped before any coverage or depth work. Writes
  // under Less / LEqual only lower stored depths, so a bound stays valid after them; the blocks
  // written since their bound was read (zstale_) have it read again from the depth plane before a
  // block is let through. Blocks that cross the framebuffer's edge are never skipped.
  // Two bounds of the triangle's depth decide: its range over the whole triangle (tri_lo_,
  // tri_hi_: two numbers per triangle and tile, from prepare_triangle), which settles most blocks
  // with one comparison each, and, only for a block whose stored bound lies inside that range, the
  // lower bound over the block itself (depth_lower_bound, some 30 operations in double).
  static int block16_index(int bx, int by) {
    static_assert(kTileSize == 64, "four 16x16 blocks per tile row");
    return ((by & (kTileSize - 1)) >> 4) * 4 + ((bx & (kTileSize - 1)) >> 4);
  }

  /// A lower bound of the depth the triangle gives any pixel centre of the 16x16 block at (bx,
  /// by), as depth_lanes computes it: z0 + b1*dz1 + b2*dz2 in float, b_k = float(E_k + bias_k) *
  /// inv2A, clamped. The same sum in double at the block's corner (E_k exact in int64, exact in
  /// double: |E_k| < 2^53) and its slopes over 15 pixels (an affine function is least at a corner
  /// of the block), less 2^-18 times the sum of the terms' magnitudes: the float evaluation
  /// rounds 5 times (each within 2^-24 of its result), so it lies far inside that.
  double depth_lower_bound(int bx, int by) const {
    const Tri& t = *t_;
    const double s = t.inv2A;
    double z = t.z0, zx = 0, zy = 0, mag = std::fabs(static_cast<double>(t.z0));
    const double dz[3] = {0.0, t.dz1, t.dz2};
    for (int e = 1; e < 3; ++e) {
      const double b = static_cast<double>(t.A[e] * bx + t.B[e] * by + t.C[e] + t.bias[e]) * s;
      const double ax = static_cast<double>(t.A[e]) * s * dz[e], ay = static_cast<double>(t.B[e]) * s * dz[e];
      z += b * dz[e];
      zx += ax;
      zy += ay;
      mag += std::fabs(b * dz[e]) + 15.0 * (std::fabs(ax) + std::fabs(ay));
    }
    const double lo = z + 15.0 * std::min(zx, 0.0) + 15.0 * std::min(zy, 0.0) - 0x1p-18 * mag;
    return clamp_depth(lo);
  }

  /// depth_lanes' clamp in double. It is monotonic: a bound of the sum, clamped, bounds the
  /// clamped depth.
  double clamp_depth(double z) const {
    return std::min(std::max(z, static_cast<double>(sh_.setup->zlo())), static_cast<double>(sh_.setup->zhi()));
  }

  /// tri_lo_ and tri_hi_: a lower and an upper bound of the depth the triangle gives any pixel
  /// centre it covers, as depth_lanes computes it. At a covered centre the unbiased edge values
  /// E_k + bias_k are >= 0 and sum to 2A, so b1, b2 >= 0 and b1 + b2 <= 1, and the exact z0 +
  /// b1*dz1 + b2*dz2 lies between the least and the greatest of z0, z0 + dz1 and z0 + dz2 (an
  /// affine function on a triangle). depth_lanes' float evaluation (b_k within 3 roundings,
  /// then 2 products and 2 sums) stays within 2^-21 of |z0| + |dz1| + |dz2| of it; the margin is
  /// 2^-18 of that, as depth_lower_bound's.
  void depth_range() {
    const Tri& t = *t_;
    const double z0 = t.z0, d1 = t.dz1, d2 = t.dz2;
    const double margin = 0x1p-18 * (std::fabs(z0) + std::fabs(d1) + std::fabs(d2));
    tri_lo_ = clamp_depth(std::min({z0, z0 + d1, z0 + d2}) - margin);
    tri_hi_ = clamp_depth(std::max({z0, z0 + d1, z0 + d2}) + margin);
  }

  /// The largest depth stored in the 16x16 block at (bx, by), inside the framebuffer (NaN, which
  /// no test passes, ignored).
  float stored_depth_max(int bx, int by) const {
    const float* row = sh_.depth + at(bx, by);
#if CGP_RASTER_AVX512
    // max_ps(v, m) is v > m ? v : m: a NaN v leaves m.
    __m512 a = _mm512_set1_ps(-std::numeric_limits<float>::infinity()), b = a;
    for (int j = 0; j < 16; j += 2, row += 2 * pitch_) {
      a = _mm512_maskz_max_ps(kAll, _mm512_loadu_ps(row), a);
      b = _mm512_maskz_max_ps(kAll, _mm512_loadu_ps(row + pitch_), b);
    }
    // The 16 maxima (no NaN among them) reduced in halves: one value, whatever the order.
    const __m512 v = _mm512_maskz_max_ps(kAll, a, b);
    const auto half = [&](int k) {  // (the masked forms: GCC 12 warns inside the others)
      return _mm256_castsi256_ps(_mm512_maskz_extracti64x4_epi64(0xF, _mm512_castps_si512(v), k));
    };
    const __m256 h = _mm256_max_ps(half(0), half(1));
    __m128 q = _mm_max_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1));
    q = _mm_max_ps(q, _mm_movehl_ps(q, q));
    q = _mm_max_ss(q, _mm_shuffle_ps(q, q, 1));
    return _mm_cvtss_f32(q);
#else
    alignas(64) float m[16];
#if defined(__SSE2__)
    __m128 a[4];
    for (auto& v : a) v = _mm_set1_ps(-std::numeric_limits<float>::infinity());
    for (int j = 0; j < 16; ++j, row += pitch_)
      for (int i = 0; i < 4; ++i) a[i] = _mm_max_ps(_mm_loadu_ps(row + 4 * i), a[i]);
    for (int i = 0; i < 4; ++i) _mm_store_ps(m + 4 * i, a[i]);
#else
    std::fill_n(m, 16, -std::numeric_limits<float>::infinity());
    for (int j = 0; j < 16; ++j, row += pitch_)
      for (int i = 0; i < 16; ++i) m[i] = row[i] > m[i] ? row[i] : m[i];
#endif
    float r = m[0];
    for (int i = 1; i < 16; ++i) r = m[i] > r ? m[i] : r;
    return r;
#endif
  }

  /// Whether every pixel of the 16x16 block at (bx, by) fails the depth test for this triangle.
  bool behind_stored_depth(int bx, int by) {
    if constexpr (!kDepth) {
      (void)bx, (void)by;
      return false;
    } else {
      if (!bounds_ || bx + 15 >= sh_.W || by + 15 >= sh_.H) return false;
      const int k = block16_index(bx, by);
      const bool less = sh_.func == CompareFunc::Less;
      const auto behind = [&](double z) { return less ? z >= zmax16_[k] : z > zmax16_[k]; };
      if (behind(tri_lo_)) return true;
      if ((zstale_ >> k) & 1u) {
        zmax16_[k] = stored_depth_max(bx, by);
        zstale_ &= ~(1u << k);
        if (behind(tri_lo_)) return true;
      }
      // Where even the triangle's greatest depth passes, no block of it is wholly behind.
      return behind(tri_hi_) && behind(depth_lower_bound(bx, by));
    }
  }

  /// The 4x4 blocks of the 16x16 block at (bx, by) that meet the region, bit 4*j + i for the block
  /// at (bx + 4i, by + 4j): region_mask of the 16x16 block in units of 4 pixels.
  unsigned region_mask4(int bx, int by) const {
    const auto first = [](int lo, int b) { return std::max(0, (lo - b) >> 2); };  // lo - b >= -15
    const auto last = [](int hi, int b) { return std::min(3, hi < b ? -1 : (hi - b) >> 2); };
    const unsigned cols = bit_range(first(rx0_, bx), last(rx1_, bx));
    const unsigned rows = bit_range(first(ry0_, by), last(ry1_, by));
    const unsigned row_nibbles = (rows & 1u) * 0x000Fu | ((rows >> 1) & 1u) * 0x00F0u |
                                 ((rows >> 2) & 1u) * 0x0F00u | ((rows >> 3) & 1u) * 0xF000u;
    return (cols * 0x1111u) & row_nibbles;
  }

  /// rejected(x, y, 3, 3) and accepted(x, y, 3, 3) of the 16 4x4 blocks of the 16x16 block at
  /// (bx, by), as bit masks (bit 4*j + i for the block at (bx + 4i, by + 4j)).
  void classify4(int bx, int by, unsigned& rej, unsigned& acc) const {
#if CGP_RASTER_AVX512
    __mmask16 r = 0, a = 0xFFFF;
    for (int e = 0; e < 3; ++e) {
      const int64_t be = edge_at(e, bx, by);
      if (narrow(be)) {
        const __m512i v = _mm512_set1_epi32(static_cast<int32_t>(be)), zero = _mm512_setzero_si512();
        r |= _mm512_cmplt_epi32_mask(_mm512_add_epi32(v, _mm512_load_si512(off16r32_[e])), zero);
        a &= _mm512_cmpge_epi32_mask(_mm512_add_epi32(v, _mm512_load_si512(off16a32_[e])), zero);
        continue;
      }
      const __m512i base = _mm512_set1_epi64(be);
      const __m512i lo = _mm512_add_epi64(base, _mm512_load_si512(off16_[e]));
      const __m512i hi = _mm512_add_epi64(base, _mm512_load_si512(off16_[e] + 8));
      const __m512i zr = _mm512_set1_epi64(rej_[e]), za = _mm512_set1_epi64(acc_[e]);
      const __m512i zero = _mm512_setzero_si512();
      r |= static_cast<__mmask16>(_mm512_cmplt_epi64_mask(_mm512_add_epi64(lo, zr), zero) |
                                  _mm512_cmplt_epi64_mask(_mm512_add_epi64(hi, zr), zero) << 8);
      a &= static_cast<__mmask16>(_mm512_cmpge_epi64_mask(_mm512_add_epi64(lo, za), zero) |
                                  _mm512_cmpge_epi64_mask(_mm512_add_epi64(hi, za), zero) << 8);
    }
    rej = r;
    acc = a;
#else
    rej = 0;
    acc = 0;
    for (int k = 0; k < 16; ++k) {
      const int x = bx + 4 * (k & 3), y = by + 4 * (k >> 2);
      rej |= static_cast<unsigned>(rejected(x, y, 3, 3)) << k;
      acc |= static_cast<unsigned>(accepted(x, y, 3, 3)) << k;
    }
#endif
  }

  unsigned pixel_mask(int x, int y) const {
#if CGP_RASTER_AVX512
    __mmask16 m = 0xFFFF;
    const __m512i zero = _mm512_setzero_si512();
    for (int e = 0; e < 3; ++e) {
      const int64_t be = edge_at(e, x, y);
      if (narrow(be)) {
        const __m512i v = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int32_t>(be)), _mm512_load_si512(off32_[e]));
        m &= _mm512_cmpge_epi32_mask(v, zero);
        continue;
      }
      const __m512i base = _mm512_set1_epi64(be);
      m &= static_cast<__mmask16>(
          _mm512_cmpge_epi64_mask(_mm512_add_epi64(base, _mm512_load_si512(off_[e])), zero) |
          _mm512_cmpge_epi64_mask(_mm512_add_epi64(base, _mm512_load_si512(off_[e] + 8)), zero) << 8);
    }
    return m;
#else
    const int64_t e0 = edge_at(0, x, y), e1 = edge_at(1, x, y), e2 = edge_at(2, x, y);
    unsigned m = 0;
    for (int k = 0; k < 16; ++k) {
      const bool in = (e0 + off_[0][k] >= 0) & (e1 + off_[1][k] >= 0) & (e2 + off_[2][k] >= 0);
      m |= static_cast<unsigned>(in) << k;
    }
    return m;
#endif
  }

  // Barycentric weights of pixel (x, y): b_k = float(E_k(x, y) + bias_k) * inv2A, from the exact
  // (unbiased) int64 edge values; the depth and the interpolation both use exactly these. A 4x4
  // block is evaluated at once in quad-lane order (lane 4*q + l is quad q = (qx, qy) = (q&1, q>>1),
  // pixel (l&1, l>>1) inside it): one int64 evaluation per edge at the block corner, plus the
  // per-lane offsets A*dx + B*dy precomputed per triangle (exact integers, so the values do not
  // depend on the stepping). The lane loops are straight-line 16-wide and vectorise.
  static constexpr int lane_dx(int i) { return ((i >> 2) & 1) * 2 + (i & 1); }
  static constexpr int lane_dy(int i) { return ((i >> 3) & 1) * 2 + ((i >> 1) & 1); }

  void prepare_triangle() {
    const Tri& t = *t_;
    if constexpr (kDepth)
      if (bounds_) depth_range();
#if CGP_RASTER_AVX512
    // The same integers as the loops below, 8 or 16 lanes at a time (this runs for every triangle
    // of every tile).
    alignas(64) static constexpr int64_t kCol[16] = {0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3};
    alignas(64) static constexpr int64_t kRow[16] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3};
    alignas(64) static constexpr int64_t kLaneX[16] = {0, 1, 0, 1, 2, 3, 2, 3, 0, 1, 0, 1, 2, 3, 2, 3};
    alignas(64) static constexpr int64_t kLaneY[16] = {0, 0, 1, 1, 0, 0, 1, 1, 2, 2, 3, 3, 2, 2, 3, 3};
    static_assert([] {
      for (int i = 0; i < 16; ++i)
        if (kLaneX[i] != lane_dx(i) || kLaneY[i] != lane_dy(i)) return false;
      return true;
    }());
    // Every offset within ±15 (|A| + |B|): below 2^29 in magnitude, they fit in 32 bits, and an
    // edge value within ±2^30 (narrow) plus any of them fits too.
    narrow_ok_ = sh_.narrow_edges;
    for (int e = 0; e < 3; ++e) narrow_ok_ = narrow_ok_ && std::abs(t.A[e]) + std::abs(t.B[e]) < (int64_t{1} << 25);
    for (int e = 0; e < 3; ++e) {
      const __m512i A = _mm512_set1_epi64(t.A[e]), B = _mm512_set1_epi64(t.B[e]);
      for (int h = 0; h < 16; h += 8) {
        const __m512i o = _mm512_add_epi64(_mm512_mullo_epi64(A, _mm512_load_si512(kCol + h)),
                                           _mm512_mullo_epi64(B, _mm512_load_si512(kRow + h)));
        _mm512_store_si512(off_[e] + h, o);
        _mm512_store_si512(off16_[e] + h, _mm512_maskz_slli_epi64(0xFF, o, 2));  // 4 (A (k&3) + B (k>>2))
        _mm512_store_si512(offq_[e] + h, _mm512_add_epi64(_mm512_mullo_epi64(A, _mm512_load_si512(kLaneX + h)),
                                                          _mm512_mullo_epi64(B, _mm512_load_si512(kLaneY + h))));
      }
      rej_[e] = std::max<int64_t>(t.A[e], 0) * 3 + std::max<int64_t>(t.B[e], 0) * 3;
      acc_[e] = std::min<int64_t>(t.A[e], 0) * 3 + std::min<int64_t>(t.B[e], 0) * 3;
      if (narrow_ok_)
        for (int h = 0; h < 16; h += 8) {
          _mm256_store_si256(reinterpret_cast<__m256i*>(off32_[e] + h),
                             _mm512_maskz_cvtepi64_epi32(0xFF, _mm512_load_si512(off_[e] + h)));
          _mm256_store_si256(reinterpret_cast<__m256i*>(offq32_[e] + h),
                             _mm512_maskz_cvtepi64_epi32(0xFF, _mm512_load_si512(offq_[e] + h)));
          const __m512i o16 = _mm512_load_si512(off16_[e] + h);
          _mm256_store_si256(reinterpret_cast<__m256i*>(off16r32_[e] + h),
                             _mm512_maskz_cvtepi64_epi32(0xFF, _mm512_add_epi64(o16, _mm512_set1_epi64(rej_[e]))));
          _mm256_store_si256(reinterpret_cast<__m256i*>(off16a32_[e] + h),
                             _mm512_maskz_cvtepi64_epi32(0xFF, _mm512_add_epi64(o16, _mm512_set1_epi64(acc_[e]))));
        }
    }
#else
    for (int e = 0; e < 3; ++e) {
      for (int k = 0; k < 16; ++k) off_[e][k] = t.A[e] * (k & 3) + t.B[e] * (k >> 2);
      for (int i = 0; i < 16; ++i) offq_[e][i] = t.A[e] * lane_dx(i) + t.B[e] * lane_dy(i);
      for (int k = 0; k < 16; ++k) off16_[e][k] = t.A[e] * (4 * (k & 3)) + t.B[e] * (4 * (k >> 2));
      rej_[e] = std::max<int64_t>(t.A[e], 0) * 3 + std::max<int64_t>(t.B[e], 0) * 3;
      acc_[e] = std::min<int64_t>(t.A[e], 0) * 3 + std::min<int64_t>(t.B[e], 0) * 3;
    }
#endif
  }

#if CGP_RASTER_AVX512
  /// Whether the 16 lanes from edge value v (plus this triangle's offsets) fit in 32 bits.
  bool narrow(int64_t v) const { return narrow_ok_ && v >= -(int64_t{1} << 30) && v <= (int64_t{1} << 30); }
#endif

  /// b[e] for e in [E0, E1) of the 16 lanes of the 4x4 block at (x, y).
  template <int E0, int E1 = 3>
  void barycentrics(int x, int y, float (&b)[3][16]) const {
    const Tri& t = *t_;
    const float s = t.inv2A;
    for (int e = E0; e < E1; ++e) {
      const int64_t base = t.A[e] * x + t.B[e] * y + t.C[e] + t.bias[e];
      const int64_t* o = offq_[e];
      float* d = b[e];
#if CGP_RASTER_AVX512
      if (narrow(base)) {  // the same integers in 32 bits: the same conversion to float
        const __m512i v =
            _mm512_add_epi32(_mm512_set1_epi32(static_cast<int32_t>(base)), _mm512_load_si512(offq32_[e]));
        _mm512_store_ps(d, _mm512_mul_ps(_mm512_maskz_cvtepi32_ps(kAll, v), _mm512_set1_ps(s)));
        continue;
      }
      const __m512i vb = _mm512_set1_epi64(base);
      const __m256 lo = _mm512_cvtepi64_ps(_mm512_add_epi64(vb, _mm512_load_si512(o)));
      const __m256 hi = _mm512_cvtepi64_ps(_mm512_add_epi64(vb, _mm512_load_si512(o + 8)));
      const __m512 v = _mm512_maskz_insertf32x8(kAll, _mm512_maskz_broadcast_f32x8(kAll, lo), hi, 1);
      _mm512_store_ps(d, _mm512_mul_ps(v, _mm512_set1_ps(s)));
#else
      for (int i = 0; i < 16; ++i) d[i] = static_cast<float>(base + o[i]) * s;
#endif
    }
  }

  /// Depth of 16 lanes: z = clamp(z0 + b1*dz1 + b2*dz2, zlo, zhi).
  void depth_lanes(const float* b1, const float* b2, float* z) const {
    const Tri& t = *t_;
    const float z0 = t.z0, dz1 = t.dz1, dz2 = t.dz2, lo = sh_.setup->zlo(), hi = sh_.setup->zhi();
    for (int i = 0; i < 16; ++i) {
      float v = z0 + b1[i] * dz1 + b2[i] * dz2;
      v = v < lo ? lo : v;  // exactly std::clamp(v, lo, hi), NaN included
      v = hi < v ? hi : v;
      z[i] = v;
    }
  }

#if !CGP_RASTER_AVX512
  template <class Cmp>
  unsigned depth_block(int x, int y, unsigned qmask, const float* z, Cmp cmp) {
    unsigned pass = 0;
    float* base = sh_.depth + at(x, y);
    for (int i = 0; i < 16; ++i) {
      if (!((qmask >> i) & 1u)) continue;
      float* d = base + static_cast<size_t>(lane_dy(i)) * pitch_ + lane_dx(i);
      if (cmp(z[i], *d)) {
        pass |= 1u << i;
        if (sh_.depth_write) *d = z[i];
      }
    }
    return pass;
  }
#endif

#if CGP_RASTER_AVX512
  /// The depth test of one 4x4 block, 16 lanes at once: z (quad-lane order) permuted to pixel
  /// rows, each row of 4 compared and written under the coverage mask (masked loads: pixels
  /// outside the mask, possibly outside the framebuffer, are never touched).
  template <int kPred>
  unsigned depth_block_simd(int x, int y, unsigned mask, const float* zq) {
    alignas(64) float zr[16];
    const __m512i perm = _mm512_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7, 8, 9, 12, 13, 10, 11, 14, 15);
    _mm512_store_ps(zr, _mm512_maskz_permutexvar_ps(kAll, perm, _mm512_load_ps(zq)));
    float* row = sh_.depth + at(x, y);
    const size_t W = static_cast<size_t>(pitch_);
    const bool write = sh_.depth_write;
    unsigned pass = 0;
    for (int j = 0; j < 4; ++j, row += W) {  // no branch on the row's mask: an empty one touches nothing
      const auto m = static_cast<__mmask8>((mask >> (4 * j)) & 0xFu);
      const __m128 zv = _mm_load_ps(zr + 4 * j);
      const __mmask8 p = _mm_mask_cmp_ps_mask(m, zv, _mm_maskz_loadu_ps(m, row), kPred);
      if (write) _mm_mask_storeu_ps(row, p, zv);
      pass |= static_cast<unsigned>(p) << (4 * j);
    }
    return to_quad_order(pass);
  }
#endif

  /// Depth test of the block's covered pixels (mask row-major, qmask the same in quad-lane order,
  /// z in quad-lane order): the passing pixels in quad-lane order.
  [[gnu::always_inline]] unsigned depth_test(int x, int y, unsigned mask, unsigned qmask, const float* z) {
#if CGP_RASTER_AVX512
    // Ordered predicates are false on NaN like C++ <, <=, ==, >, >=; != is true on NaN: unordered.
    (void)qmask;
    switch (sh_.func) {
      case CompareFunc::Never: return 0;
      case CompareFunc::Less: return depth_block_simd<_CMP_LT_OQ>(x, y, mask, z);
      case CompareFunc::Equal: return depth_block_simd<_CMP_EQ_OQ>(x, y, mask, z);
      case CompareFunc::LEqual: return depth_block_simd<_CMP_LE_OQ>(x, y, mask, z);
      case CompareFunc::Greater: return depth_block_simd<_CMP_GT_OQ>(x, y, mask, z);
      case CompareFunc::NotEqual: return depth_block_simd<_CMP_NEQ_UQ>(x, y, mask, z);
      case CompareFunc::GEqual: return depth_block_simd<_CMP_GE_OQ>(x, y, mask, z);
      case CompareFunc::Always: break;
    }
    return depth_block_simd<_CMP_TRUE_UQ>(x, y, mask, z);
#else
    (void)mask;
    switch (sh_.func) {
      case CompareFunc::Never: return 0;
      case CompareFunc::Less: return depth_block(x, y, qmask, z, [](float a, float d) { return a < d; });
      case CompareFunc::Equal: return depth_block(x, y, qmask, z, [](float a, float d) { return a == d; });
      case CompareFunc::LEqual: return depth_block(x, y, qmask, z, [](float a, float d) { return a <= d; });
      case CompareFunc::Greater: return depth_block(x, y, qmask, z, [](float a, float d) { return a > d; });
      case CompareFunc::NotEqual: return depth_block(x, y, qmask, z, [](float a, float d) { return a != d; });
      case CompareFunc::GEqual: return depth_block(x, y, qmask, z, [](float a, float d) { return a >= d; });
      case CompareFunc::Always: break;
    }
    return depth_block(x, y, qmask, z, [](float, float) { return true; });
#endif
  }

  /// Perspective-correct varyings of 16 lanes: a0 + (b1*d1 + b2*d2) / (b0*iw0 + b1*iw1 + b2*iw2),
  /// the reciprocal taken once per lane; written to dst[f * stride + lane].
  void interpolate(const float (&b)[3][16], float* dst, int stride) const {
    const Tri& t = *t_;
#if CGP_RASTER_AVX512
    const __m512 b0 = _mm512_load_ps(b[0]), b1 = _mm512_load_ps(b[1]), b2 = _mm512_load_ps(b[2]);
    const __m512 q = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(b0, _mm512_set1_ps(t.iw0)),
                                                 _mm512_mul_ps(b1, _mm512_set1_ps(t.iw1))),
                                   _mm512_mul_ps(b2, _mm512_set1_ps(t.iw2)));
    const __m512 r = _mm512_div_ps(_mm512_set1_ps(1.0f), q);
    for (int f = 0; f < K; ++f) {
      const __m512 s =
          _mm512_add_ps(_mm512_mul_ps(b1, _mm512_set1_ps(t.d1[f])), _mm512_mul_ps(b2, _mm512_set1_ps(t.d2[f])));
      _mm512_store_ps(dst + f * stride, _mm512_add_ps(_mm512_set1_ps(t.a0[f]), _mm512_mul_ps(s, r)));
    }
#else
    alignas(64) float r[16];
    const float iw0 = t.iw0, iw1 = t.iw1, iw2 = t.iw2;
    for (int i = 0; i < 16; ++i) r[i] = 1.0f / (b[0][i] * iw0 + b[1][i] * iw1 + b[2][i] * iw2);
    for (int f = 0; f < K; ++f) {
      const float a0 = t.a0[f], d1 = t.d1[f], d2 = t.d2[f];
      float* o = dst + f * stride;
      for (int i = 0; i < 16; ++i) o[i] = a0 + (b[1][i] * d1 + b[2][i] * d2) * r[i];
    }
#endif
  }

  void block4(int x, int y, unsigned mask) {
    const unsigned cov = to_quad_order(mask);
    alignas(64) float b[3][16];
    unsigned live = cov;
    if constexpr (kDepth) {
      barycentrics<1>(x, y, b);  // depth needs b1 and b2; b0 only the interpolation after it
      alignas(64) float z[16];
      depth_lanes(b[1], b[2], z);
      live = depth_test(x, y, mask, cov, z);
      if (!live) return;
      if (sh_.depth_write) zstale_ |= 1u << block16_index(x, y);
      if constexpr (K > 0) barycentrics<0, 1>(x, y, b);
    } else if constexpr (K > 0) {
      barycentrics<0>(x, y, b);
    }
    live_any_ = true;
#if CGP_RASTER_AVX512
    if constexpr (kPixelLanes) {
      if (pixels_) {
        // Every pixel live: a batch of its own, as below. Otherwise the live pixels join the
        // batch of single pixels.
        if (live == 0xFFFFu) {
          if (pixels_hold_block(x, y)) flush_pixels(pix_);
          Batch& w = whole_;
          interpolate(b, w.soa, N);
          for (int q = 0; q < 4; ++q) w.add_quad(x, y, q, cov, live);
          w.full_block = true;
          flush(w);
          return;
        }
        alignas(64) float blk[K * 16];
        interpolate(b, blk, 16);
        append_pixels(x, y, cov, live, blk);
        return;
      }
    }
#endif
    if constexpr (Q == 4) {
      if ((live & 0x000Fu) && (live & 0x00F0u) && (live & 0x0F00u) && (live & 0xF000u)) {
        // Four live quads: the block is a batch of its own, interpolated straight into it and
        // shaded now. Quads still waiting in the partial batch are written later, so one in this
        // block (an earlier triangle's, which this block's passed its depth test against) goes
        // first.
        if (part_.holds_quad_in(x, y)) flush(part_);
        Batch& w = whole_;
        if constexpr (K > 0) interpolate(b, w.soa, N);
        for (int q = 0; q < 4; ++q) w.add_quad(x, y, q, cov, live);
        w.full_block = live == 0xFFFFu;
        flush(w);
        return;
      }
    }
    alignas(64) float blk[(K > 0 ? K : 1) * 16];
    if constexpr (K > 0) interpolate(b, blk, 16);
    Batch& p = part_;
    for (int q = 0; q < 4; ++q) {
      if (!((live >> (4 * q)) & 0xFu)) continue;
      if constexpr (K > 0)
        for (int f = 0; f < K; ++f) std::memcpy(&p.soa[f * N + 4 * p.nq], &blk[f * 16 + 4 * q], 4 * sizeof(float));
      p.add_quad(x, y, q, cov, live);
      if (p.nq == Q) flush(p);
    }
  }

  /// GL UNORM8 as to_unorm8() (clamp, floor(c * 255 + 0.5), NaN -> 0), written to vectorise.
  static uint32_t unorm8(float c) {
    c = c > 0.0f ? c : 0.0f;
    c = c < 1.0f ? c : 1.0f;
    return static_cast<uint32_t>(static_cast<int>(c * 255.0f + 0.5f));
  }

  void pack_rgba8(const float (&col)[4][N], uint32_t* packed) const {
#if CGP_RASTER_AVX512
    if constexpr (N % 16 == 0) {
      const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
      const __m512 s255 = _mm512_set1_ps(255.0f), half = _mm512_set1_ps(0.5f);
      for (int i = 0; i < N; i += 16) {
        __m512i p = _mm512_setzero_si512();
        for (int k = 0; k < 4; ++k) {
          // max(c, 0) is c > 0 ? c : 0 (NaN -> 0); min(c, 1) is c < 1 ? c : 1; cvtt truncates.
          const __m512 c = _mm512_maskz_min_ps(kAll, _mm512_maskz_max_ps(kAll, _mm512_load_ps(&col[k][i]), zero), one);
          const __m512i u = _mm512_maskz_cvttps_epi32(kAll, _mm512_add_ps(_mm512_mul_ps(c, s255), half));
          p = _mm512_or_si512(p, _mm512_maskz_slli_epi32(kAll, u, static_cast<unsigned>(8 * k)));
        }
        _mm512_store_si512(packed + i, p);
      }
      return;
    }
#endif
#if defined(__SSE2__)
    if constexpr (N % 4 == 0) {
      const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
      const __m128 s255 = _mm_set1_ps(255.0f), half = _mm_set1_ps(0.5f);
      for (int i = 0; i < N; i += 4) {
        __m128i p = _mm_setzero_si128();
        for (int k = 0; k < 4; ++k) {
          const __m128 c = _mm_min_ps(_mm_max_ps(_mm_load_ps(&col[k][i]), zero), one);
          const __m128i u = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(c, s255), half));
          p = _mm_or_si128(p, _mm_sll_epi32(u, _mm_cvtsi32_si128(8 * k)));
        }
        _mm_store_si128(reinterpret_cast<__m128i*>(packed + i), p);
      }
      return;
    }
#endif
    for (int i = 0; i < N; ++i)
      packed[i] = unorm8(col[0][i]) | unorm8(col[1][i]) << 8 | unorm8(col[2][i]) << 16 | unorm8(col[3][i]) << 24;
  }

  /// The 16 packed lanes of the batch's block at (qx[0], qy[0]) in quad-lane order, as 4 pixel rows.
  void write_block(const Batch& bt, const uint32_t (&packed)[N]) const {
    static_assert(N >= 16);
    uint8_t* row = sh_.rgba8 + at(bt.qx[0], bt.qy[0]) * 4;
    const size_t pitch = static_cast<size_t>(pitch_) * 4;
#if CGP_RASTER_AVX512
    const __m512i perm = _mm512_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7, 8, 9, 12, 13, 10, 11, 14, 15);
    const __m512i v = _mm512_maskz_permutexvar_epi32(kAll, perm, _mm512_load_si512(packed));
    alignas(64) uint32_t rows[16];
    _mm512_store_si512(rows, v);
    for (int j = 0; j < 4; ++j) std::memcpy(row + j * pitch, &rows[4 * j], 16);
#else
    for (int j = 0; j < 4; ++j) {
      const int q = (j >> 1) * 2, l = (j & 1) * 2;
      std::memcpy(row + j * pitch, &packed[4 * q + l], 8);
      std::memcpy(row + j * pitch + 8, &packed[4 * q + 4 + l], 8);
    }
#endif
  }

#if CGP_RASTER_AVX512
  /// Whether a pixel of the 4x4 block at (x, y) waits in the batch of single pixels.
  bool pixels_hold_block(int x, int y) const {
    const PixelBatch& p = pix_;
    const __mmask16 valid = static_cast<__mmask16>((1u << p.n) - 1u);  // n < 16 between appends
    const __m512i hi = _mm512_set1_epi32(~3);
    const __m512i bx = _mm512_maskz_and_epi32(kAll, _mm512_load_si512(p.px), hi);
    const __m512i by = _mm512_maskz_and_epi32(kAll, _mm512_load_si512(p.py), hi);
    return (_mm512_mask_cmpeq_epi32_mask(valid, bx, _mm512_set1_epi32(x)) &
            _mm512_mask_cmpeq_epi32_mask(valid, by, _mm512_set1_epi32(y))) != 0;
  }

  /// Appends the live pixels of the 4x4 block at (x, y) (quad-lane order, blk its K interpolated
  /// rows of 16 lanes) to the batch of single pixels, each with its quad's differences of
  /// kLodInput, and counts their quads as flush does; shades the first N when N are waiting.
  void append_pixels(int x, int y, unsigned cov, unsigned live, const float* blk) {
    // The quads with a live pixel (bit 4q of any), counted as flush counts them: their covered
    // pixels shaded, the rest helpers. One update per counter (not per quad: the counters share
    // cache lines and a store per quad stalls the loads after it).
    unsigned any = live | live >> 1;
    any = (any | any >> 2) & 0x1111u;
    const int nq = std::popcount(any), nc = std::popcount(cov & any * 0xFu);
    st_.quads += static_cast<uint64_t>(nq);
    st_.fragments_shaded += static_cast<uint64_t>(nc);
    st_.helper_lanes += static_cast<uint64_t>(4 * nq - nc);
    st_.fragments_passed_depth += static_cast<uint64_t>(std::popcount(live));
    PixelBatch& p = pix_;
    constexpr int C = PixelBatch::kCap;
    const int n = p.n;  // (the intrinsics' stores may alias p.n: read once)
    const auto m = static_cast<__mmask16>(live);
    for (int f = 0; f < K; ++f)
      _mm512_storeu_ps(p.soa + f * C + n, _mm512_maskz_compress_ps(m, _mm512_load_ps(blk + f * 16)));
    // Each lane's quad's first, second and third pixel (lanes 4q, 4q + 1, 4q + 2).
    const __m512i i0 = _mm512_setr_epi32(0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12);
    const __m512i i1 = _mm512_maskz_add_epi32(kAll, i0, _mm512_set1_epi32(1));
    const __m512i i2 = _mm512_maskz_add_epi32(kAll, i0, _mm512_set1_epi32(2));
    constexpr int o = Layout::offset[kLodIndex];
    const __m512 s = _mm512_load_ps(blk + o * 16), t = _mm512_load_ps(blk + (o + 1) * 16);
    const __m512 s0 = _mm512_maskz_permutexvar_ps(kAll, i0, s), t0 = _mm512_maskz_permutexvar_ps(kAll, i0, t);
    const __m512 d[4] = {_mm512_sub_ps(_mm512_maskz_permutexvar_ps(kAll, i1, s), s0),
                         _mm512_sub_ps(_mm512_maskz_permutexvar_ps(kAll, i1, t), t0),
                         _mm512_sub_ps(_mm512_maskz_permutexvar_ps(kAll, i2, s), s0),
                         _mm512_sub_ps(_mm512_maskz_permutexvar_ps(kAll, i2, t), t0)};
    for (int k = 0; k < 4; ++k) _mm512_storeu_ps(p.soa + (K + k) * C + n, _mm512_maskz_compress_ps(m, d[k]));
    const __m512i dx = _mm512_setr_epi32(0, 1, 0, 1, 2, 3, 2, 3, 0, 1, 0, 1, 2, 3, 2, 3);
    const __m512i dy = _mm512_setr_epi32(0, 0, 1, 1, 0, 0, 1, 1, 2, 2, 3, 3, 2, 2, 3, 3);
    const __m512i px = _mm512_maskz_add_epi32(kAll, dx, _mm512_set1_epi32(x));
    const __m512i py = _mm512_maskz_add_epi32(kAll, dy, _mm512_set1_epi32(y));
    _mm512_storeu_si512(p.px + n, _mm512_maskz_compress_epi32(m, px));
    _mm512_storeu_si512(p.py + n, _mm512_maskz_compress_epi32(m, py));
    p.n = n + std::popcount(live);
    if (p.n >= N) flush_pixels(p);
  }

  /// Shade the first (up to N) pixels of the batch of single pixels and write them; the rest
  /// move down. Padding lanes repeat lane 0 and are not written.
  CGP_FLATTEN void flush_pixels(PixelBatch& p) {
    if (p.n == 0) return;
    constexpr int C = PixelBatch::kCap;
    const int m = std::min(p.n, N);
    for (int r = 0; r < PixelBatch::kRows; ++r)
      for (int i = m; i < N; ++i) p.soa[r * C + i] = p.soa[r * C];
    typename FP::template Input<L> in;
    Layout::template fill_input<L>(in, p.soa, C);
    constexpr auto bindings = FP::template Input<L>::bindings();
    const cg::PixelLanes lanes{&(in.*(std::get<kLodIndex>(bindings).member)), p.soa + K * C, p.soa + (K + 1) * C,
                               p.soa + (K + 2) * C, p.soa + (K + 3) * C};
    cg::t_pixel_lanes = &lanes;
    const cg::float4_t<L> c = FP::template main<L, Ctx>(in, fu_, ctx_);
    cg::t_pixel_lanes = nullptr;
    alignas(64) float col[4][N];
    for (int k = 0; k < 4; ++k) cg::store_lanes(c[k], col[k]);
    alignas(64) uint32_t packed[N];
    pack_rgba8(col, packed);
    uint8_t* const rgba8 = sh_.rgba8;
    float* const rgba32f = sh_.rgba32f;
    for (int i = 0; i < m; ++i) {
      const size_t px = at(p.px[i], p.py[i]);
      std::memcpy(rgba8 + px * 4, &packed[i], 4);
      if (rgba32f)
        for (int k = 0; k < 4; ++k) rgba32f[px * 4 + k] = col[k][i];
    }
    const int rest = p.n - m;
    if (rest > 0) {  // lanes N … 2N − 1 down, whole rows of N (fixed-size copies)
      for (int r = 0; r < PixelBatch::kRows; ++r) std::memcpy(p.soa + r * C, p.soa + r * C + N, sizeof(float) * N);
      std::memcpy(p.px, p.px + N, sizeof(int32_t) * N);
      std::memcpy(p.py, p.py + N, sizeof(int32_t) * N);
    }
    p.n = rest;
  }
#endif

  /// Shade the batched quads and write their live pixels. flatten: the fragment program and every
  /// Cg helper it calls are inlined into the batch loop (GCC 12 otherwise leaves expand, saturate
  /// and the fixed_size simd operators out of line).
  CGP_FLATTEN void flush(Batch& bt) {
    if (bt.nq == 0) return;
    if constexpr (Q > 1) {
      for (int q = bt.nq; q < Q; ++q) {  // pad with copies of quad 0 (never written)
        bt.qx[q] = bt.qx[0];
        bt.qy[q] = bt.qy[0];
        bt.cov[q] = bt.live[q] = 0;
        if constexpr (K > 0)
          for (int f = 0; f < K; ++f) std::memcpy(&bt.soa[f * N + 4 * q], &bt.soa[f * N], 4 * sizeof(float));
      }
    }
    typename FP::template Input<L> in;
    Layout::template fill_input<L>(in, bt.soa);
    if constexpr (kDump) ctx_.begin_batch();
    const cg::float4_t<L> c = FP::template main<L, Ctx>(in, fu_, ctx_);
    alignas(64) float col[4][N];
    for (int k = 0; k < 4; ++k) cg::store_lanes(c[k], col[k]);
    alignas(64) uint32_t packed[N];  // RGBA8, little-endian byte order r, g, b, a
    pack_rgba8(col, packed);
    if (Q == 4 && bt.full_block) {  // one whole 4x4 block, every pixel live: four 16-byte row writes
      bt.full_block = false;
      if (!sh_.rgba32f && !kDump) {
        st_.quads += 4;
        st_.fragments_shaded += 16;
        st_.fragments_passed_depth += 16;
        if constexpr (Q == 4) write_block(bt, packed);
        bt.nq = 0;
        return;
      }
    }

    for (int q = 0; q < bt.nq; ++q) {
      const int nc = std::popcount(bt.cov[q]);
      ++st_.quads;
      st_.fragments_shaded += static_cast<uint64_t>(nc);
      st_.helper_lanes += static_cast<uint64_t>(4 - nc);
      st_.fragments_passed_depth += static_cast<uint64_t>(std::popcount(bt.live[q]));
      const size_t p0 = at(bt.qx[q], bt.qy[q]);
      if (bt.live[q] == 0xFu && !sh_.rgba32f && !kDump) {  // whole quad: two 8-byte row writes
        std::memcpy(sh_.rgba8 + p0 * 4, &packed[q * 4], 8);
        std::memcpy(sh_.rgba8 + (p0 + static_cast<size_t>(pitch_)) * 4, &packed[q * 4 + 2], 8);
        continue;
      }
      for (int l = 0; l < 4; ++l) {
        if (!((bt.live[q] >> l) & 1u)) continue;
        const int i = q * 4 + l;
        const size_t p = p0 + static_cast<size_t>(l >> 1) * static_cast<size_t>(pitch_) + static_cast<size_t>(l & 1);
        std::memcpy(sh_.rgba8 + p * 4, &packed[i], 4);
        if (sh_.rgba32f) {
          float* f = sh_.rgba32f + p * 4;
          for (int k = 0; k < 4; ++k) f[k] = col[k][i];
        }
        if constexpr (kDump) {  // the dump buffers are packed: width pixels a row
          const size_t d = static_cast<size_t>(bt.qy[q] + (l >> 1)) * static_cast<size_t>(sh_.W) +
                           static_cast<size_t>(bt.qx[q] + (l & 1));
          for (const auto& v : sh_.dump->vars)
            for (int k = 0; k < v.comps; ++k) v.buf->data[d * v.comps + k] = bt.soa[(v.offset + k) * N + i];
          ctx_.write(i, d);
        }
      }
    }
    bt.nq = 0;
  }

  const RasterShared<K>& sh_;
  const typename FP::Uniforms& fu_;
  FrameStats& out_;
  FrameStats st_;
  Ctx ctx_;
  const int pitch_;  // sh_.pitch
  /// Pixel (x, y)'s index in the framebuffer's planes.
  size_t at(int x, int y) const {
    return static_cast<size_t>(y) * static_cast<size_t>(pitch_) + static_cast<size_t>(x);
  }
  const Tri* t_ = nullptr;
  int rx0_ = 0, rx1_ = -1, ry0_ = 0, ry1_ = -1;
  bool live_any_ = false;
  alignas(64) int64_t off_[3][16];    // row-major pixel offsets (coverage masks)
  alignas(64) int64_t offq_[3][16];   // quad-lane-order pixel offsets (barycentrics)
  alignas(64) int64_t off16_[3][16];  // 4x4-block corner offsets inside a 16x16 block
  int64_t rej_[3], acc_[3];           // rejected() / accepted() corner terms of a 4x4 block
#if CGP_RASTER_AVX512
  // The same offsets in 32 bits, for edge values that allow it (narrow): off_, offq_, and off16_
  // plus rej_ / acc_.
  alignas(64) int32_t off32_[3][16], offq32_[3][16], off16r32_[3][16], off16a32_[3][16];
  bool narrow_ok_ = false;
#endif
  bool bounds_ = false;               // depth bounds per 16x16 block in use (Less / LEqual)
  double tri_lo_ = 0, tri_hi_ = 0;    // the triangle's depth range (depth_range), when bounds_
  float zmax16_[16];                  // upper bounds of the depths stored in the tile's 16x16 blocks
  unsigned zstale_ = 0;               // blocks written since their bound was read, bit block16_index
  Batch part_;   // quads of partly live 4x4 blocks, packed in rasterization order
  Batch whole_;  // (16 lanes) one 4x4 block whose four quads are live, shaded at once
#if CGP_RASTER_AVX512
  bool pixels_ = false;  // kPixelLanes and in use: partly live blocks go to pix_, not part_
  struct NoPixelBatch {};
  [[no_unique_address]] std::conditional_t<kPixelLanes, PixelBatch, NoPixelBatch> pix_;
#endif
};

}  // namespace cgp::detail
