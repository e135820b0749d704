// Per-thread event counters that code outside the pipeline (texture units) adds to, and that the
// pipeline sums into FrameStats after each draw. Plain thread_local integers: no atomics, no locks
// on the fragment path.
#pragma once

#include <cstdint>

namespace cgp {

struct TextureCounters {
  static constexpr int kUnits = 8;
  uint64_t calls[kUnits] = {};   ///< lanes sampled per texture unit
  uint64_t texels[kUnits] = {};  ///< texels read per texture unit
};

/// This thread's counters. Units outside [0, kUnits) are not counted.
inline TextureCounters& thread_texture_counters() {
  thread_local TextureCounters counters;
  return counters;
}

}  // namespace cgp
