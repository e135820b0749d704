// 16-lane float vectors for the texture units' batch code (sampler.cpp, normalizers.cpp):
// std::experimental::simd, one AVX-512 register, two AVX2 or four SSE registers. Internal to
// textures/.
#pragma once

#include <cstdint>
#include <experimental/simd>
#include <immintrin.h>

// libstdc++'s simd masks under clang 14 with AVX-512 ignore where() (pipeline/lanes.h says more).
#if defined(__clang__) && defined(__AVX512F__)
#error "cgpipe: clang with AVX-512 miscompiles std::experimental::simd masks; add -mno-avx512f or use g++"
#endif

namespace tex::simd16 {

namespace stdx = std::experimental;
inline constexpr int kW = 16;
using vf = stdx::fixed_size_simd<float, kW>;
using vi = stdx::fixed_size_simd<int32_t, kW>;
using vu = stdx::fixed_size_simd<uint32_t, kW>;

/// sqrt on 16 lanes (correctly rounded, as std::sqrt); with AVX-512 through the zero-masked form
/// (GCC 12's unmasked one trips -Wuninitialized inside the intrinsic header, PR105593).
[[gnu::always_inline]] inline vf vsqrt(vf x) {
#if defined(__AVX512F__)
  alignas(64) float a[kW];
  x.copy_to(a, stdx::vector_aligned);
  _mm512_store_ps(a, _mm512_maskz_sqrt_ps(static_cast<__mmask16>(0xFFFF), _mm512_load_ps(a)));
  return vf(a, stdx::vector_aligned);
#else
  return stdx::sqrt(x);
#endif
}

}  // namespace tex::simd16
