// ThreadPool::parallel_for (the template half of the pool; the rest is in framebuffer.cpp).
//
// Why our own pool rather than oneTBB: no dependency; an exact inline mode (threads = 0) that is
// the reference for determinism tests; and the one scheduling rule the tiles want, which a
// general scheduler does not promise: the same thread takes the same jobs from one call to the
// next (its home range), so a tile's framebuffer lines are in the cache of the core that wrote
// them the frame before; a thread done with its range takes the others' last jobs, one at a time.
// Tiles are independent and each tile processes its triangles in submission order, so the image
// does not depend on which thread takes which tile. The only synchronisation is one
// condition-variable wake per batch and one per finish, and one compare-and-swap per job on the
// word of the range it comes from (its owner's cache line); no lock is taken per tile or per
// fragment.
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
