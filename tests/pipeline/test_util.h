// Helpers for the pipeline tests: window-space vertices, drawing, pixel access.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "simple_programs.h"

namespace testutil {

using testprog::Vertex;
using F4 = cg::float4_t<float>;

/// A vertex at window position (x, y) of a framebuffer with viewport = whole framebuffer,
/// with clip w = w (exact for power-of-two sizes and dyadic x, y, w).
inline Vertex win(const cgp::Framebuffer& fb, double x, double y, float z = 0.0f, float w = 1.0f,
                  F4 a0 = F4(0.0f), F4 a1 = F4(0.0f)) {
  const double nx = 2.0 * x / fb.width() - 1.0, ny = 2.0 * y / fb.height() - 1.0;
  return testprog::vtx(static_cast<float>(nx * w), static_cast<float>(ny * w), z * w, w, a0, a1);
}

template <class FP>
cgp::FrameStats draw(cgp::Framebuffer& fb, const cgp::RasterState& st, const std::vector<Vertex>& v,
                     const std::vector<uint32_t>& idx = {}, const typename FP::Uniforms& fu = {},
                     cgp::LaneMode lanes = cgp::LaneMode::Simd, cgp::ThreadPool* pool = nullptr,
                     cgp::DumpBuffers* dumps = nullptr) {
  cgp::FrameStats stats;
  cgp::DrawOptions o;
  o.pool = pool;
  o.lanes = lanes;
  o.stats = &stats;
  o.dumps = dumps;
  cgp::Pipeline<testprog::PassVP, FP>::draw(fb, st, v, idx, testprog::PassVP::Uniforms{}, fu, o);
  return stats;
}

inline const uint8_t* px(const cgp::Framebuffer& fb, int x, int y) {
  return fb.rgba8() + (static_cast<size_t>(y) * fb.pitch() + x) * 4;
}
inline bool lit(const cgp::Framebuffer& fb, int x, int y) { return px(fb, x, y)[0] != 0; }
inline int count_lit(const cgp::Framebuffer& fb) {
  int n = 0;
  for (int y = 0; y < fb.height(); ++y)
    for (int x = 0; x < fb.width(); ++x) n += lit(fb, x, y);
  return n;
}

}  // namespace testutil
