// Math normalization methods that can stand in for a normalization cube map (issue: normalization
// profiler). Each takes n vectors as separate x, y, z arrays and writes the unit vectors.
//
// Every method is deterministic on one machine. RsqrtEstimate and RsqrtNewton use the CPU's
// reciprocal square root estimate (SSE rsqrtss, about 12 bits): its bits are not specified by the
// ISA and differ between Intel and AMD parts, so results of those two methods (only) may differ
// between machines.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace tex {

enum class MathNormalize : uint8_t {
  Float,          ///< v * (1 / sqrt(dot(v, v))) in fp32, dot summed x, y, z left to right
  Reference,      ///< through double: correctly rounded to float at the end (the error baseline)
  RsqrtEstimate,  ///< v * rsqrt_estimate(dot(v, v)) (SSE rsqrtss)
  RsqrtNewton,    ///< the estimate plus one Newton-Raphson step y * (1.5 − 0.5·d·y²)
  BitTrick,       ///< the classic 0x5f3759df inverse square root with one Newton step
  Half,           ///< every operation rounded to IEEE fp16 (Cg's `half` on fp30-class hardware)
  Fixed,          ///< every operation rounded to Cg's `fixed`: s1.10 fixed point, clamped to [−2, 2)
  None,           ///< the raw vector, unnormalized: the floor a profile compares against
};
std::string_view to_string(MathNormalize);
bool parse(std::string_view, MathNormalize&);

/// Round a float to the nearest IEEE binary16 value (ties to even; overflow to ±inf; NaN kept).
float round_to_half(float x);
/// Round to Cg `fixed` (s1.10: multiples of 2^-10 in [−2, 2 − 2^-10], ties to even; NaN -> 0).
float round_to_fixed(float x);

/// Normalize one vector with a method. Zero vectors: Float/Half/RsqrtEstimate/RsqrtNewton/BitTrick
/// give what their formula gives (inf·0 = NaN, as a GPU's normalize does); Reference gives (0,0,0)
/// (any NaN component: NaN; infinite components: the unit vector along the infinite ones);
/// Fixed saturates (its range cannot hold a length above 2).
std::array<float, 3> normalize_one(MathNormalize m, float x, float y, float z);
/// Normalize n vectors (SoA), 16 at a time: the same bits as normalize_one. Output arrays may alias
/// the inputs.
void normalize_batch(MathNormalize m, const float* x, const float* y, const float* z, int n, float* nx,
                     float* ny, float* nz);
/// The same, range-compressed as a texCUBE result: out[c * n + i] = 0.5 * n_c + 0.5 for c = 0, 1, 2
/// and out[3 * n + i] = 1 (the sampler's form of a math stand-in for the cube map).
void normalize_batch_rgba(MathNormalize m, const float* x, const float* y, const float* z, int n, float* out);

}  // namespace tex
