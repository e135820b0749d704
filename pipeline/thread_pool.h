// ThreadPool::parallel_for (the template half of the pool; the rest is in framebuffer.cpp).
//
// Why our own pool rather than oneTBB: no dependency; an exact inline mode (threads = 0) that is
// the reference for determinism tests; and nothing to gain from work stealing. Tiles are
// independent and each tile processes its triangles in submission order, so the image does not
// depend on which thread takes which tile: a shared atomic job counter is all the scheduling
// needed. The only synchronisation is one condition-variable wake per batch and one per finish;
// no lock is taken per tile or per fragment.
#pragma once

#include <type_traits>

#include "pipeline.h"

namespace cgp {

template <class F>
void ThreadPool::parallel_for(int count, F&& job) {
  if (count <= 0) return;
  if (workers_.empty() || count == 1) {
    for (int i = 0; i < count; ++i) job(i);
    return;
  }
  using Fn = std::remove_reference_t<F>;
  run_batch(count, [](void* ctx, int i) { (*static_cast<Fn*>(ctx))(i); },
            const_cast<void*>(static_cast<const void*>(&job)));
}

}  // namespace cgp
