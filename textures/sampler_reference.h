// Internal to textures/ (and its tests and benchmarks): the samplers' reference scalar path.
// sample2D / sampleCube take a vectorised fast path for the common cases (8-bit UNORM RGB/RGBA,
// REPEAT on power-of-two sizes or CLAMP_TO_EDGE, no sRGB, non-seamless cubes; textures/README.md)
// that gives the same bits as these functions; these always take the lane-by-lane scalar code.
#pragma once

#include "textures/sampler.h"

namespace tex::detail {

void sample2D_reference(const Sampler2D& sampler, const float* s, const float* t, int n, float* out,
                        float lod = 0.0f);
void sample2D_reference(const Sampler2D& sampler, const float* s, const float* t, const LaneDerivatives& d, int n,
                        float* out);
void sampleCube_reference(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n,
                          float* out, float lod = 0.0f);
/// Whether sample2D / sampleCube would take the fast path for this sampler.
bool fast_path_applies(const Sampler2D& sampler);
bool fast_path_applies(const SamplerCube& sampler);

}  // namespace tex::detail
