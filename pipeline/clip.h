// Homogeneous clipping (Sutherland-Hodgman in clip space).
//
// Planes, as dist(v) = a*x + b*y + c*z + d*w >= 0 inside:
//   0 near  z >= -w          1 far   z <= w            (the GL view volume in z)
//   2..5    the guard band:  x, y within the window-space rectangle [kGuardMin, kGuardMax] px,
//           expressed in clip space for the current viewport (so fixed point never overflows)
//   6..9    the view volume in x and y (|x|, |y| <= w): used only for trivial rejection; pixels
//           outside the viewport are removed by the scissor to the viewport instead.
// Only triangles with a vertex outside one of planes 0..5 are clipped, and only against those
// planes. Intersections are computed from the inside vertex towards the outside one, so an edge
// shared by two triangles gets bit-identical new vertices (watertight). Varyings at new vertices
// are interpolated linearly in clip space, which is correct under perspective. Clipping runs in
// double precision: vertices 1e6..1e8 px off screen still give accurate new vertices.
#pragma once

#include <cmath>
#include <cstring>

namespace cgp::detail {

inline constexpr int kSubPixelBits = 8;
inline constexpr int kSubPixels = 1 << kSubPixelBits;
/// Guard band in window pixels. Window coordinates stay in [-2^14, 2^15], i.e. within 2^23 in
/// 24.8 fixed point: edge coefficients fit 25 bits and every edge-function value (A*x + B*y + C)
/// stays below 2^51, exact in int64 (and the framebuffer, at most 2^14 px, lies well inside).
inline constexpr double kGuardMin = -16384.0;
inline constexpr double kGuardMax = 32768.0;

struct ClipPlanes {
  double p[10][4];
  static constexpr unsigned kClipMask = 0x3F;  // planes that are really clipped against
  static constexpr unsigned kViewMask = 0x3C3; // near, far, view x/y: trivial rejection

  /// hw, hh: half viewport size; cx, cy: viewport centre (window pixels).
  void init(double hw, double hh, double cx, double cy) {
    // window x = cx + hw * x/w >= G  <=>  x - ((G - cx) / hw) * w >= 0   (w > 0)
    const auto g = [](double G, double c, double h) { return (G - c) / h; };
    const double lo_x = g(kGuardMin + 1.0, cx, hw), hi_x = g(kGuardMax - 1.0, cx, hw);
    const double lo_y = g(kGuardMin + 1.0, cy, hh), hi_y = g(kGuardMax - 1.0, cy, hh);
    const double planes[10][4] = {
        {0, 0, 1, 1},  {0, 0, -1, 1}, {1, 0, 0, -lo_x}, {-1, 0, 0, hi_x}, {0, 1, 0, -lo_y},
        {0, -1, 0, hi_y}, {1, 0, 0, 1},  {-1, 0, 0, 1},    {0, 1, 0, 1},     {0, -1, 0, 1},
    };
    std::memcpy(p, planes, sizeof p);
  }
  template <class T>
  double dist(int i, const T* v) const {
    return p[i][0] * v[0] + p[i][1] * v[1] + p[i][2] * v[2] + p[i][3] * v[3];
  }
  /// Bit i set when v is outside plane i.
  unsigned outcode(const float* v) const {
    unsigned c = 0;
    for (int i = 0; i < 10; ++i)
      if (dist(i, v) < 0.0) c |= 1u << i;
    return c;
  }
};

/// A convex polygon of up to kMax vertices of S floats (clip position, then varyings).
template <int S>
struct ClipPolygon {
  static constexpr int kMax = 3 + 6 + 1;  // each plane adds at most one vertex
  double v[kMax][S];
  int n = 0;
};

/// Clip `in` against the planes in `mask`; the result is in `in` (n < 3: nothing left).
template <int S>
void clip_polygon(ClipPolygon<S>& in, const ClipPlanes& planes, unsigned mask) {
  ClipPolygon<S> tmp;
  ClipPolygon<S>* src = &in;
  ClipPolygon<S>* dst = &tmp;
  for (int pl = 0; pl < 6; ++pl) {
    if (!(mask & (1u << pl))) continue;
    dst->n = 0;
    const int n = src->n;
    for (int i = 0; i < n; ++i) {
      const double* a = src->v[i];
      const double* b = src->v[(i + 1) % n];
      const double da = planes.dist(pl, a), db = planes.dist(pl, b);
      if (da >= 0.0) std::memcpy(dst->v[dst->n++], a, sizeof(double) * S);
      // A new vertex only for a strict crossing (a vertex on the plane is kept as it is).
      if ((da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0)) {
        const double* pin = da > 0.0 ? a : b;   // from the inside vertex ...
        const double* pout = da > 0.0 ? b : a;  // ... towards the outside one
        const double din = da > 0.0 ? da : db, dout = da > 0.0 ? db : da;
        const double t = din / (din - dout);
        double* o = dst->v[dst->n++];
        for (int k = 0; k < S; ++k) o[k] = pin[k] + t * (pout[k] - pin[k]);
      }
      if (dst->n >= ClipPolygon<S>::kMax - 1) break;  // cannot happen for convex input; be safe
    }
    std::swap(src, dst);
    if (src->n < 3) break;
  }
  if (src != &in) {
    in.n = src->n;
    std::memcpy(in.v, src->v, sizeof(double) * S * static_cast<size_t>(src->n));
  }
}

}  // namespace cgp::detail
