// Triangle setup and binning: clip-space triangles -> fixed-point edge functions -> 64x64 tile bins.
//
// Window coordinates follow GL: y up, pixel (x, y) has its centre at (x + 0.5, y + 0.5).
// Vertices are snapped to 8 sub-pixel bits (round to nearest). After setup every triangle is
// counter-clockwise (v1, v2 swapped for clockwise input), and edge k (opposite vertex k, from
// v[k+1] to v[k+2]) has the function E_k(p) = A*px + B*py + C, positive inside.
//
// FILL RULE (top-left, stated in GL's y-up window coordinates): a pixel centre exactly on an edge
// is covered when the edge is a LEFT edge (the interior lies to its right, +x: A > 0) or a TOP
// edge (horizontal with the interior below it, -y: A == 0 and B < 0). This is the D3D/Vulkan
// top-left rule with "top" meaning larger window y; it makes meshes watertight with no pixel hit
// twice. The rule is folded into setup: the coverage constant is C - 1 for edges that are neither
// top nor left, so the inner loops test only E >= 0 on integers.
//
// Edge values are evaluated in pixel units: E(x, y) = Ap*x + Bp*y + Cp for integer pixel (x, y),
// with Ap = 256*A, Bp = 256*B and Cp = C + 128*(A + B): exact int64 (see kGuardMin/kGuardMax).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "clip.h"
#include "pipeline.h"
#include "thread_pool.h"

namespace cgp::detail {

// kTileSize (64) and kTileShift are in pipeline.h: the framebuffer keeps per-tile state.

/// One set-up triangle: edges, bounding box and interpolation planes for K varyings.
template <int K>
struct SetupTri {
  int64_t A[3], B[3], C[3];  ///< pixel-unit edge functions, fill-rule biased: covered iff >= 0
  int64_t bias[3];           ///< 0 or 1: the unbiased value is E + bias (barycentrics)
  int x0, y0, x1, y1;        ///< inclusive pixel bounding box, clamped to the scissor
  float inv2A;               ///< 1 / (2 * area) in edge units
  float z0, dz1, dz2;        ///< window z = z0 + b1*dz1 + b2*dz2
  float iw0, iw1, iw2;       ///< 1/w per vertex, scaled so the largest is 1
  float a0[K > 0 ? K : 1], d1[K > 0 ? K : 1], d2[K > 0 ? K : 1];  ///< a0 + (b1*d1 + b2*d2) / q
};

struct Scissor {
  int x0, y0, x1, y1;  ///< half-open [x0, x1) x [y0, y1)
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

inline int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

/// One (tile, triangle) entry of binning.
struct BinPair {
  uint32_t tile, tri;
};

/// The arrays a draw's setup fills. Pipeline::draw keeps one per thread from draw to draw
/// (DrawScratch in pipeline_impl.h), so that a draw reuses the previous draw's memory instead of
/// allocating, and page-faulting, the same amount again.
template <int K>
struct SetupStorage {
  /// LargeArrayAllocator: the large arrays on huge pages; bins is resized uninitialised (every
  /// slot is written by bin()).
  template <class T>
  using Vec = std::vector<T, LargeArrayAllocator<T>>;
  Vec<SetupTri<K>> tris;
  Vec<BinPair> pairs;
  Vec<const SetupTri<K>*> bins;
  Vec<uint32_t> tile_start, active_tiles, fill;
  size_t capacity_bytes() const {
    return tris.capacity() * sizeof(SetupTri<K>) + pairs.capacity() * sizeof(BinPair) +
           bins.capacity() * sizeof(const SetupTri<K>*) +
           (tile_start.capacity() + active_tiles.capacity() + fill.capacity()) * sizeof(uint32_t);
  }
};

/// Triangle setup for one draw: clipping, culling, snapping, edge functions, binning. Its arrays
/// live in `storage` (emptied here, their capacity kept), which must outlive it.
template <int K>
class TriangleSetup {
 public:
  static constexpr int S = 4 + K;  // floats per clip vertex

  TriangleSetup(const Framebuffer& fb, const RasterState& st, SetupStorage<K>& storage)
      : state_(st), tris_(storage.tris), pairs_(storage.pairs), tile_start_(storage.tile_start),
        bins_(storage.bins), active_tiles_(storage.active_tiles), fill_(storage.fill) {
    tris_.clear();
    pairs_.clear();
    tile_start_.clear();
    bins_.clear();
    active_tiles_.clear();
    fill_.clear();
    const Viewport& vp = st.viewport;
    int vx = vp.x, vy = vp.y, vw = vp.width, vh = vp.height;
    if (vw == 0 && vh == 0) {
      vx = 0;
      vy = 0;
      vw = fb.width();
      vh = fb.height();
    }
    hw_ = 0.5 * vw;
    hh_ = 0.5 * vh;
    cx_ = vx + hw_;
    cy_ = vy + hh_;
    hz_ = 0.5 * (static_cast<double>(vp.depth_far) - vp.depth_near);
    cz_ = 0.5 * (static_cast<double>(vp.depth_far) + vp.depth_near);
    zlo_ = std::clamp(std::min(vp.depth_near, vp.depth_far), 0.0f, 1.0f);
    zhi_ = std::clamp(std::max(vp.depth_near, vp.depth_far), 0.0f, 1.0f);
    // The scissor is the viewport within the framebuffer (GL clips to the view volume).
    const int64_t sx0 = std::max<int64_t>(0, vx), sy0 = std::max<int64_t>(0, vy);
    const int64_t sx1 = std::min<int64_t>(fb.width(), static_cast<int64_t>(vx) + std::max(0, vw));
    const int64_t sy1 = std::min<int64_t>(fb.height(), static_cast<int64_t>(vy) + std::max(0, vh));
    scissor_ = {static_cast<int>(sx0), static_cast<int>(sy0), static_cast<int>(std::max(sx0, sx1)),
                static_cast<int>(std::max(sy0, sy1))};
    if (vw <= 0 || vh <= 0) scissor_ = {0, 0, 0, 0};
    if (!scissor_.empty()) planes_.init(hw_, hh_, cx_, cy_);
    tiles_x_ = (fb.width() + kTileSize - 1) >> kTileShift;
    tiles_y_ = (fb.height() + kTileSize - 1) >> kTileShift;
  }

  const Scissor& scissor() const { return scissor_; }
  float zlo() const { return zlo_; }
  float zhi() const { return zhi_; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  typename SetupStorage<K>::template Vec<SetupTri<K>>& tris() { return tris_; }
  const typename SetupStorage<K>::template Vec<SetupTri<K>>& tris() const { return tris_; }

  /// Room for about `triangles` triangles before the first add (a hint, capped at 2^24), so that
  /// a draw's setup does not reallocate and copy its triangles mid-way: for a mesh of 4.2 million
  /// triangles, copying the growing arrays took a fifth of the draw, with the old cap of 2^20. Only
  /// address space is reserved; the pages are touched as triangles are added.
  void reserve(size_t triangles) {
    triangles = std::min<size_t>(triangles, size_t(1) << 24);
    tris_.reserve(triangles);
    pairs_.reserve(2 * triangles);
  }

  /// One assembled triangle: three vertices of S floats (clip position, then K varyings).
  void add(const float* v0, const float* v1, const float* v2, FrameStats& st) {
    ++st.triangles_in;
    const float* v[3] = {v0, v1, v2};
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 4; ++c)
        if (!std::isfinite(v[i][c])) {
          ++st.triangles_nonfinite;
          return;
        }
    if (scissor_.empty()) {
      ++st.triangles_outside;
      return;
    }
    const unsigned o0 = planes_.outcode(v0), o1 = planes_.outcode(v1), o2 = planes_.outcode(v2);
    if (o0 & o1 & o2 & ClipPlanes::kViewMask) {
      ++st.triangles_outside;
      return;
    }
    const unsigned clip = (o0 | o1 | o2) & ClipPlanes::kClipMask;
    if (!clip) {
      if (!(v0[3] > 0.0f && v1[3] > 0.0f && v2[3] > 0.0f)) {  // only w == 0 at (0,0,0,0) gets here
        ++st.triangles_degenerate;
        return;
      }
      switch (setup(v0, v1, v2)) {
        case Result::Culled: ++st.triangles_culled; break;
        case Result::Degenerate: ++st.triangles_degenerate; break;
        default: break;
      }
      return;
    }
    ++st.triangles_clipped;
    ClipPolygon<S> poly;
    poly.n = 3;
    for (int i = 0; i < 3; ++i) std::copy(v[i], v[i] + S, poly.v[i]);
    clip_polygon(poly, planes_, clip);
    if (poly.n < 3) {
      ++st.triangles_outside;  // nothing of it inside the view volume
      return;
    }
    for (int i = 0; i < poly.n; ++i)
      if (!(poly.v[i][3] > 0.0)) {  // only (0,0,0,0) survives all planes with w <= 0
        ++st.triangles_degenerate;
        return;
      }
    bool emitted = false, culled = false;
    for (int i = 1; i + 1 < poly.n; ++i) {
      const Result r = setup(poly.v[0], poly.v[i], poly.v[i + 1]);
      emitted |= r == Result::Ok || r == Result::Empty;
      culled |= r == Result::Culled;
    }
    if (!emitted) ++(culled ? st.triangles_culled : st.triangles_degenerate);
  }

  /// Bin every set-up triangle into the tiles its bounding box touches (rejecting tiles that lie
  /// wholly outside one edge). Produces, per tile, the triangles in submission order.
  void bin(FrameStats& st) {
    collect(st);
    const size_t ntiles = static_cast<size_t>(tiles_x_) * static_cast<size_t>(tiles_y_);
    tile_start_.assign(ntiles + 1, 0);
    for (size_t i = 0; i < ntiles; ++i) tile_start_[i + 1] = tile_start_[i] + fill_[i];
    bins_.resize(pairs_.size());  // every slot written below
    std::copy(tile_start_.begin(), tile_start_.end() - 1, fill_.begin());
    for (const auto& p : pairs_) bins_[fill_[p.tile]++] = &tris_[p.tri];  // stable: submission order
    list_active_tiles();
  }

  /// The first half of binning, for one part of a draw set up on its own (a chunk of its
  /// triangles, see bin_parts): the (tile, triangle) pairs in submission order, and per tile the
  /// number of pairs in fill_.
  void collect(FrameStats& st) {
    const size_t ntiles = static_cast<size_t>(tiles_x_) * static_cast<size_t>(tiles_y_);
    fill_.assign(ntiles, 0);
    pairs_.clear();
    for (uint32_t t = 0; t < tris_.size(); ++t) {
      const SetupTri<K>& tr = tris_[t];
      const int tx0 = tr.x0 >> kTileShift, tx1 = tr.x1 >> kTileShift;
      const int ty0 = tr.y0 >> kTileShift, ty1 = tr.y1 >> kTileShift;
      const bool single = tx0 == tx1 && ty0 == ty1;
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
          if (!single && tile_rejected(tr, tx, ty)) {
            ++st.tiles_empty;
            continue;
          }
          const uint32_t tile = static_cast<uint32_t>(ty * tiles_x_ + tx);
          pairs_.push_back({tile, t});
          ++fill_[tile];
        }
    }
  }

  /// Bins the triangles of `parts` (consecutive chunks of this draw's triangles, each set up and
  /// collect()ed on its own, with the same framebuffer and state) into this setup's bins: per
  /// tile, part 0's triangles first, each part's in its order, so the bins are exactly those
  /// bin() gives for the same triangles added here one by one. The bins point into the parts'
  /// triangles, which must outlive this setup's use. The parts are scattered in parallel.
  void bin_parts(std::span<TriangleSetup<K>> parts, ThreadPool& pool) {
    const size_t ntiles = static_cast<size_t>(tiles_x_) * static_cast<size_t>(tiles_y_);
    tile_start_.assign(ntiles + 1, 0);
    for (size_t i = 0; i < ntiles; ++i) {  // part p's first slot in tile i: the parts before it
      uint32_t at = tile_start_[i];
      for (TriangleSetup<K>& part : parts) {
        const uint32_t n = part.fill_[i];
        part.fill_[i] = at;
        at += n;
      }
      tile_start_[i + 1] = at;
    }
    bins_.resize(tile_start_[ntiles]);  // every slot written below
    pool.parallel_for(static_cast<int>(parts.size()), [&](int p) {
      TriangleSetup<K>& part = parts[static_cast<size_t>(p)];
      for (const auto& pr : part.pairs_) bins_[part.fill_[pr.tile]++] = &part.tris_[pr.tri];
    });
    list_active_tiles();
  }

  std::span<const uint32_t> active_tiles() const { return active_tiles_; }
  /// The triangles binned into `tile`, in submission order.
  const SetupTri<K>* const* bin_begin(uint32_t tile) const { return bins_.data() + tile_start_[tile]; }
  const SetupTri<K>* const* bin_end(uint32_t tile) const { return bins_.data() + tile_start_[tile + 1]; }

 private:
  enum class Result { Ok, Culled, Degenerate, Empty };

  void list_active_tiles() {
    active_tiles_.clear();
    for (size_t i = 0; i + 1 < tile_start_.size(); ++i)
      if (tile_start_[i + 1] > tile_start_[i]) active_tiles_.push_back(static_cast<uint32_t>(i));
  }

  static bool tile_rejected(const SetupTri<K>& tr, int tx, int ty) {
    const int64_t x = static_cast<int64_t>(tx) << kTileShift, y = static_cast<int64_t>(ty) << kTileShift;
    for (int e = 0; e < 3; ++e) {
      const int64_t v = tr.A[e] * x + tr.B[e] * y + tr.C[e] + std::max<int64_t>(tr.A[e], 0) * (kTileSize - 1) +
                        std::max<int64_t>(tr.B[e], 0) * (kTileSize - 1);
      if (v < 0) return true;
    }
    return false;
  }

  template <class T>  // float (unclipped input) or double (clipped polygon)
  Result setup(const T* p0, const T* p1, const T* p2) {
    const T* v[3] = {p0, p1, p2};
    double wx[3], wy[3], wz[3], iw[3];
    int64_t X[3], Y[3];
    for (int i = 0; i < 3; ++i) {
      const double rw = 1.0 / static_cast<double>(v[i][3]);
      if (!std::isfinite(rw)) return Result::Degenerate;
      iw[i] = rw;
      wx[i] = cx_ + hw_ * (v[i][0] * rw);
      wy[i] = cy_ + hh_ * (v[i][1] * rw);
      wz[i] = cz_ + hz_ * (v[i][2] * rw);
      // Clipping keeps vertices inside the guard band up to rounding; clamp the rest.
      wx[i] = std::clamp(wx[i], kGuardMin, kGuardMax);
      wy[i] = std::clamp(wy[i], kGuardMin, kGuardMax);
      X[i] = static_cast<int64_t>(std::floor(wx[i] * kSubPixels + 0.5));
      Y[i] = static_cast<int64_t>(std::floor(wy[i] * kSubPixels + 0.5));
    }
    const int64_t area2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area2 == 0) return Result::Degenerate;
    const bool ccw = area2 > 0;
    const bool front = ccw == (state_.front == FrontFace::CCW);
    switch (state_.cull) {
      case CullFace::None: break;
      case CullFace::Back: if (!front) return Result::Culled; break;
      case CullFace::Front: if (front) return Result::Culled; break;
      case CullFace::FrontAndBack: return Result::Culled;
    }
    int o[3] = {0, 1, 2};
    if (!ccw) std::swap(o[1], o[2]);

    SetupTri<K> t;
    const int64_t minX = std::min({X[0], X[1], X[2]}), maxX = std::max({X[0], X[1], X[2]});
    const int64_t minY = std::min({Y[0], Y[1], Y[2]}), maxY = std::max({Y[0], Y[1], Y[2]});
    // Pixels whose centre (x*256 + 128) lies in [min, max].
    const int64_t bx0 = -floor_div(-(minX - kSubPixels / 2), kSubPixels);
    const int64_t bx1 = floor_div(maxX - kSubPixels / 2, kSubPixels);
    const int64_t by0 = -floor_div(-(minY - kSubPixels / 2), kSubPixels);
    const int64_t by1 = floor_div(maxY - kSubPixels / 2, kSubPixels);
    t.x0 = static_cast<int>(std::max<int64_t>(bx0, scissor_.x0));
    t.x1 = static_cast<int>(std::min<int64_t>(bx1, scissor_.x1 - 1));
    t.y0 = static_cast<int>(std::max<int64_t>(by0, scissor_.y0));
    t.y1 = static_cast<int>(std::min<int64_t>(by1, scissor_.y1 - 1));
    if (t.x0 > t.x1 || t.y0 > t.y1) return Result::Empty;  // covers no pixel centre

    for (int k = 0; k < 3; ++k) {
      const int a = o[(k + 1) % 3], b = o[(k + 2) % 3];
      const int64_t A = Y[a] - Y[b], B = X[b] - X[a];
      const int64_t C = X[a] * Y[b] - X[b] * Y[a];
      const bool top_left = A > 0 || (A == 0 && B < 0);
      t.bias[k] = top_left ? 0 : 1;
      t.A[k] = A * kSubPixels;
      t.B[k] = B * kSubPixels;
      t.C[k] = C + (A + B) * (kSubPixels / 2) - t.bias[k];
    }
    const double a2 = static_cast<double>(ccw ? area2 : -area2);
    t.inv2A = static_cast<float>(1.0 / a2);
    const double z0 = wz[o[0]], z1 = wz[o[1]], z2 = wz[o[2]];
    t.z0 = static_cast<float>(z0);
    t.dz1 = static_cast<float>(z1 - z0);
    t.dz2 = static_cast<float>(z2 - z0);
    // 1/w scaled so the largest is 1, each at least 2^-100 (as if the nearest vertex's w were no
    // less than 2^-100 of the farthest one's). Below that a float weight is denormal or 0, and on the
    // far edge (b0 = 0) the interpolation divides 0 by 0 (w -> 0+). The cap moves a covered pixel's
    // varyings by under 2^-48 of their range (a non-zero barycentric is >= 2^-52); only projective
    // ratios of values ~w at the near vertex (a.x / a.w there) are not resolved beyond 2^100.
    const double iwmin = std::min({iw[0], iw[1], iw[2]});
    const double iwmax = std::min(std::max({iw[0], iw[1], iw[2]}), iwmin * 0x1p100);
    const double s0 = std::min(iw[o[0]] / iwmax, 1.0), s1 = std::min(iw[o[1]] / iwmax, 1.0),
                 s2 = std::min(iw[o[2]] / iwmax, 1.0);
    t.iw0 = static_cast<float>(s0);
    t.iw1 = static_cast<float>(s1);
    t.iw2 = static_cast<float>(s2);
    // Varyings are clamped to ±2^126 so that differences of two vertex values (d1, d2) and the
    // partial sums of the interpolation stay finite in float (3e38 - (-3e38) would be inf).
    constexpr double kVaryingMax = 0x1p126;
    for (int f = 0; f < K; ++f) {
      const double a0 = std::clamp<double>(v[o[0]][4 + f], -kVaryingMax, kVaryingMax);
      const double a1 = std::clamp<double>(v[o[1]][4 + f], -kVaryingMax, kVaryingMax);
      const double a2v = std::clamp<double>(v[o[2]][4 + f], -kVaryingMax, kVaryingMax);
      t.a0[f] = static_cast<float>(a0);
      t.d1[f] = static_cast<float>((a1 - a0) * s1);
      t.d2[f] = static_cast<float>((a2v - a0) * s2);
    }
    tris_.push_back(t);
    return Result::Ok;
  }

  RasterState state_;
  double hw_, hh_, cx_, cy_, hz_, cz_;
  float zlo_, zhi_;
  Scissor scissor_;
  ClipPlanes planes_{};
  int tiles_x_, tiles_y_;
  template <class T>
  using Vec = typename SetupStorage<K>::template Vec<T>;
  Vec<SetupTri<K>>& tris_;
  Vec<BinPair>& pairs_;
  Vec<uint32_t>& tile_start_;
  Vec<const SetupTri<K>*>& bins_;
  Vec<uint32_t>& active_tiles_;
  Vec<uint32_t>& fill_;
};

}  // namespace cgp::detail
