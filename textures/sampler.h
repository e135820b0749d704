// Texture units: the sampler handles fragment programs hold, and the batch sampling entry points.
//
// CONTRACT (other folders code against this header; extend it, do not break it):
//   - A sampler handle is small and trivially copyable: a pointer to an immutable texture plus the
//     sampler state, like a GL texture unit binding. Programs keep handles in their Uniforms struct.
//   - Batch sampling takes coordinates for n fragments as separate arrays (structure of arrays) and
//     writes RGBA as out[c * n + i] (c = 0..3 for r, g, b, a). When n % 4 == 0 the fragments are
//     whole 2x2 quads (lane i: quad i/4, x = i&1, y = (i>>1)&1) and the level of detail is computed
//     per quad from the coordinate differences inside it. When n is not a multiple of 4 there are no
//     derivatives and the caller's explicit lod (default 0) is used.
//   - Sampling the same coordinates gives the same bits whatever n, order, or thread.
#pragma once

#include <cstdint>
#include <string_view>

namespace tex {

class Texture2D;
class TextureCube;

enum class Filter : uint8_t {
  Nearest, Linear,
  NearestMipmapNearest, LinearMipmapNearest, NearestMipmapLinear, LinearMipmapLinear,
};
enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
/// exact: float weights and float texel values. hardware: fixed-point filtering as GPU texture
/// units do it (8 fractional weight bits; see textures/README.md for every rounding choice).
enum class Precision : uint8_t { Exact, Hardware };

/// How texCUBE(normalizeCube, v) answers: a real cube texture, or a math normalization standing in
/// for it and returning the range-compressed 0.5 * n + 0.5 (so the program's expand() gives n back).
enum class NormalizeMethod : uint8_t {
  CubeMap,   ///< sample the bound cube texture (the Toolkit's way)
  Math,      ///< v * (1 / sqrt(dot(v, v))) in float
  Reference, ///< correctly rounded through double
  None,      ///< the raw vector, unnormalized (the floor a profile compares against)
};

struct SamplerState {
  Filter min_filter = Filter::NearestMipmapLinear;  // GL defaults
  Filter mag_filter = Filter::Linear;
  Wrap wrap_s = Wrap::Repeat;
  Wrap wrap_t = Wrap::Repeat;
  Precision precision = Precision::Exact;
  bool seamless = false;  ///< cube maps: filter across faces (GL_TEXTURE_CUBE_MAP_SEAMLESS)
  bool srgb = false;      ///< decode sRGB-encoded colour texels to linear before filtering
  float lod_bias = 0.0f;
};

/// sampler2D: a bound 2D texture.
struct Sampler2D {
  const Texture2D* texture = nullptr;
  SamplerState state{};
  int unit = 0;  ///< texture unit number, for statistics and --explain
};

/// samplerCUBE: a bound cube texture, or a normalization method standing in for one.
struct SamplerCube {
  const TextureCube* texture = nullptr;  ///< may be null unless method == CubeMap
  SamplerState state{.min_filter = Filter::Linear, .wrap_s = Wrap::ClampToEdge, .wrap_t = Wrap::ClampToEdge};
  NormalizeMethod method = NormalizeMethod::CubeMap;
  /// With method == Math: which math normalization (textures/normalizers.h; 0 = MathNormalize::Float).
  uint8_t math = 0;
  /// After a cube lookup: expand, normalize in float, range-compress again (a profiler method).
  bool renormalize = false;
  int unit = 0;
};

/// tex2D on n fragments. s, t: n floats each; out: 4*n floats (SoA, see above).
void sample2D(const Sampler2D& sampler, const float* s, const float* t, int n, float* out, float lod = 0.0f);
/// Each lane's own 2x2 quad differences of the coordinate, n floats each, in coordinate units:
/// dsdx = s at the quad's second pixel − s at its first, dsdy = s at its third − s at its first,
/// the same for t: the coarse differences sample2D takes from a whole quad's lanes.
struct LaneDerivatives {
  const float* dsdx;
  const float* dtdx;
  const float* dsdy;
  const float* dtdy;
};
/// tex2D on n lanes that are single pixels rather than whole quads (any n): as sample2D on their
/// quads, each lane's level of detail from its differences in d.
void sample2D(const Sampler2D& sampler, const float* s, const float* t, const LaneDerivatives& d, int n, float* out);
/// texCUBE on n fragments. x, y, z: the direction's components, n floats each; out: 4*n floats.
void sampleCube(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n, float* out);
/// texCUBElod: as sampleCube, with the explicit lod used when n % 4 != 0 (sampleCube uses 0).
void sampleCube(const SamplerCube& sampler, const float* x, const float* y, const float* z, int n, float* out,
                float lod);

/// Whether a cube lookup through this sampler reads the other lanes of its 2x2 quad: a bound cube
/// texture whose level of detail matters (mip selection, or different min and mag texel filters).
bool reads_quad(const SamplerCube& sampler);

/// The face (GL order 0…5 = +X, −X, +Y, −Y, +Z, −Z) and face coordinates (s, t) in [0, 1] a
/// direction selects (GL 4.6 §8.13, Table 8.19). Ties: Z if |rz| >= |rx| and |rz| >= |ry|, else Y
/// if |ry| >= |rx|, else X. The zero vector and any NaN component give +Z, s = t = 0.5.
struct CubeCoord {
  int face;
  float s, t;
};
CubeCoord cube_face_coord(float x, float y, float z);

/// Largest difference between Precision::Hardware and Precision::Exact for one bilinear lookup, as
/// a fraction of the largest difference between the texels of its footprint (weights are off by at
/// most 1/512 on each axis), plus float rounding. Trilinear adds kHardwareMipFractionBound.
inline constexpr float kHardwareBilinearBound = 2.0f / 512.0f;
inline constexpr float kHardwareMipFractionBound = 1.0f / 512.0f;

// Every sample call adds to cgp::thread_texture_counters() (pipeline/counters.h) for its unit.

std::string_view to_string(Filter);
std::string_view to_string(Wrap);
std::string_view to_string(Precision);
std::string_view to_string(NormalizeMethod);
/// Parse the names to_string gives (GL-style lower case: "linear_mipmap_linear", "repeat",
/// "clamp_to_edge", "exact", "hardware", "cubemap", "math" …); false if unknown.
bool parse(std::string_view, Filter&);
bool parse(std::string_view, Wrap&);
bool parse(std::string_view, Precision&);
bool parse(std::string_view, NormalizeMethod&);

}  // namespace tex
