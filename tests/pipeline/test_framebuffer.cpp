#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "pipeline/pipeline.h"
#include "test_util.h"

TEST(Framebuffer, RejectsBadSizesWithClearMessage) {
  try {
    cgp::Framebuffer fb(0, 400);
    FAIL() << "no exception";
  } catch (const cgp::Error& e) {
    EXPECT_EQ(std::string(e.what()), "framebuffer size 0x400 is invalid: each side must be 1..16384");
  }
  EXPECT_THROW(cgp::Framebuffer(16385, 10), cgp::Error);
  EXPECT_THROW(cgp::Framebuffer(10, 16385), cgp::Error);
  EXPECT_THROW(cgp::Framebuffer(-1, 5), cgp::Error);
  EXPECT_NO_THROW(cgp::Framebuffer(1, 1));
}

TEST(Framebuffer, ClearRoundsToNearestAndHashSeesChanges) {
  cgp::Framebuffer fb(8, 4, {.depth = true, .float_color = true});
  ASSERT_NE(fb.depth(), nullptr);
  ASSERT_NE(fb.rgba32f(), nullptr);
  fb.clear({0.1f, 0.3f, 0.6f, 0.0f}, 0.25f);
  const uint8_t* p = fb.rgba8() + (3 * fb.pitch() + 5) * 4;
  EXPECT_EQ(p[0], 26);
  EXPECT_EQ(p[1], 77);
  EXPECT_EQ(p[2], 153);
  EXPECT_EQ(p[3], 0);
  EXPECT_EQ(fb.depth()[2 * fb.pitch() + 1], 0.25f);
  EXPECT_EQ(fb.rgba32f()[2], 0.6f);
  fb.clear({2.0f, -1.0f, std::nanf(""), 0.5f}, 3.0f);
  EXPECT_EQ(fb.rgba8()[0], 255);
  EXPECT_EQ(fb.rgba8()[1], 0);
  EXPECT_EQ(fb.rgba8()[2], 0);
  EXPECT_EQ(fb.rgba8()[3], 128);
  EXPECT_EQ(fb.depth()[0], 1.0f);
  const uint64_t h = fb.hash();
  fb.rgba8()[13] ^= 1;
  EXPECT_NE(fb.hash(), h);
  fb.rgba8()[13] ^= 1;
  EXPECT_EQ(fb.hash(), h);
  cgp::Framebuffer nodepth(8, 4);
  EXPECT_EQ(nodepth.depth(), nullptr);
  EXPECT_EQ(nodepth.rgba32f(), nullptr);
}

// Rows an odd number of cache lines apart (pitch_for), and the packed copies row by row.
TEST(Framebuffer, PitchIsAnOddNumberOfCacheLinesAndImagesArePacked) {
  EXPECT_EQ(cgp::Framebuffer::pitch_for(1024), 1040);
  EXPECT_EQ(cgp::Framebuffer::pitch_for(2048), 2064);
  EXPECT_EQ(cgp::Framebuffer::pitch_for(1000), 1008);
  EXPECT_EQ(cgp::Framebuffer::pitch_for(1), 16);
  EXPECT_EQ(cgp::Framebuffer::pitch_for(17), 48);
  for (int w = 1; w <= 4200; ++w) {
    const int p = cgp::Framebuffer::pitch_for(w);
    ASSERT_GE(p, w);
    ASSERT_LT(p, w + 32);
    ASSERT_EQ(p % 16, 0);
    ASSERT_EQ((p / 16) % 2, 1) << w;  // 64-byte lines of RGBA8 or float depth
  }
  const int W = 70, H = 3;
  cgp::Framebuffer fb(W, H, {.depth = true, .float_color = true});
  EXPECT_EQ(fb.pitch(), 80);
  fb.clear({0, 0, 0, 0}, 1.0f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * fb.pitch() + x;
      fb.rgba8()[4 * i] = static_cast<uint8_t>(x + 3 * y);
      fb.depth()[i] = static_cast<float>(x * 100 + y);
      fb.rgba32f()[4 * i + 1] = static_cast<float>(y);
    }
  const std::vector<uint8_t> c = fb.rgba8_image();
  const std::vector<float> z = fb.depth_image(), f = fb.rgba32f_image();
  ASSERT_EQ(c.size(), static_cast<size_t>(4 * W * H));
  ASSERT_EQ(z.size(), static_cast<size_t>(W * H));
  ASSERT_EQ(f.size(), static_cast<size_t>(4 * W * H));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      EXPECT_EQ(c[4 * i], static_cast<uint8_t>(x + 3 * y));
      EXPECT_EQ(z[i], static_cast<float>(x * 100 + y));
      EXPECT_EQ(f[4 * i + 1], static_cast<float>(y));
    }
  EXPECT_TRUE(cgp::Framebuffer(8, 8).depth_image().empty());
}

// A clear is recorded and written by the next draw's tile jobs (every tile, the ones no triangle
// touches too) or by the first access: the result must equal a clear written at once.
TEST(Framebuffer, RecordedClearEqualsAClearWrittenAtOnce) {
  using testutil::win;
  // 200 x 150: 4 x 3 tiles, the last column and row partial.
  const int W = 200, H = 150;
  cgp::Framebuffer fresh(W, H, {.depth = true, .float_color = true});  // a new one reads as cleared to 0, depth 1
  const size_t last = static_cast<size_t>(H - 1) * fresh.pitch() + (W - 1);
  EXPECT_EQ(fresh.rgba8()[4 * last + 3], 0);
  EXPECT_EQ(fresh.depth()[last], 1.0f);
  EXPECT_EQ(fresh.rgba32f()[4 * last], 0.0f);

  cgp::RasterState st;
  st.depth_test = true;
  cgp::Framebuffer probe(W, H);
  // One small triangle inside tile (1, 1): the other 11 tiles are only cleared.
  const std::vector<testutil::Vertex> tri = {win(probe, 70, 70, -0.5f), win(probe, 120, 72, -0.5f),
                                             win(probe, 90, 110, -0.5f)};
  auto render = [&](bool write_clear_first, int threads, int draws) {
    cgp::Framebuffer fb(W, H, {.depth = true, .float_color = true});
    fb.clear({0.25f, 0.5f, 0.75f, 1.0f}, 0.5f);
    if (write_clear_first) (void)fb.rgba8();  // the access writes the clear now
    cgp::ThreadPool pool(threads);
    for (int d = 0; d < draws; ++d)
      testutil::draw<testprog::FlatFP>(fb, st, tri, {}, {}, cgp::LaneMode::Simd, threads ? &pool : nullptr);
    return fb;
  };
  const cgp::Framebuffer ref = render(true, 0, 1);
  EXPECT_EQ(testutil::px(ref, 0, 0)[0], 64);
  EXPECT_EQ(testutil::px(ref, W - 1, H - 1)[2], 191);
  EXPECT_EQ(ref.depth()[(H - 1) * ref.pitch() + (W - 1)], 0.5f);
  EXPECT_EQ(testutil::px(ref, 90, 80)[0], 255);  // the triangle
  EXPECT_EQ(ref.depth()[80 * ref.pitch() + 90], 0.25f);
  for (int threads : {0, 2, 3})
    for (int draws : {0, 1, 2}) {
      const cgp::Framebuffer fb = render(false, threads, draws);
      const cgp::Framebuffer want = draws ? ref : render(true, 0, 0);
      EXPECT_EQ(fb.hash(), want.hash()) << threads << " threads, " << draws << " draws";
      EXPECT_EQ(fb.rgba32f_image(), want.rgba32f_image());
    }
  // A copy of a framebuffer with a recorded clear holds the cleared values.
  cgp::Framebuffer a(W, H, {.depth = true});
  a.clear({1.0f, 0.0f, 0.0f, 1.0f}, 0.0f);
  const cgp::Framebuffer b = a;
  EXPECT_EQ(b.rgba8()[0], 255);
  EXPECT_EQ(b.depth()[(H - 1) * b.pitch() + (W - 1)], 0.0f);
  EXPECT_EQ(a.hash(), b.hash());
}

namespace {
/// The VmFlags line of the mapping of /proc/self/smaps that holds `p` ("" when not found).
std::string vm_flags_of(const void* p) {
  std::ifstream f("/proc/self/smaps");
  const auto a = reinterpret_cast<uintptr_t>(p);
  bool inside = false;
  for (std::string line; std::getline(f, line);) {
    uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') inside = lo <= a && a < hi;
    else if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}
/// The kernel offers transparent huge pages to a madvise(MADV_HUGEPAGE) call.
bool thp_available() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string s;
  std::getline(f, s);
  return !s.empty() && s.find("[never]") == std::string::npos;
}
}  // namespace

TEST(Framebuffer, LargeDrawArraysAreOnHugePagesPlanesAndSmallBlocksCacheAligned) {
  // A draw's array of 16 MiB is 2 MiB aligned and advised as huge pages; a small one is 64-byte
  // aligned (whole cache lines) and left alone, as are the framebuffer planes of any size.
  using Large = cgp::detail::LargeArrayAllocator<float>;
  std::vector<float, Large> big(size_t(2048) * 2048);
  std::vector<float, Large> small(1000);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(big.data()) % cgp::detail::kHugePageBytes, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(small.data()) % 64, 0u);
  // Just below the threshold: cache-line aligned, no huge-page alignment asked for.
  EXPECT_EQ(Large::alignment(cgp::detail::kHugePageBytes / 4 - 1), std::align_val_t{64});
  EXPECT_EQ(Large::alignment(cgp::detail::kHugePageBytes / 4), std::align_val_t{cgp::detail::kHugePageBytes});
  EXPECT_EQ(cgp::detail::CacheAlignedAllocator<float>::alignment(size_t(1) << 30), std::align_val_t{64});
  // Rebinding keeps the kind (std::vector<bool>-like containers and node allocators rebind).
  static_assert(std::is_same_v<std::allocator_traits<Large>::rebind_alloc<double>,
                               cgp::detail::LargeArrayAllocator<double>>);
  const std::string flags = vm_flags_of(big.data());
  ASSERT_FALSE(flags.empty()) << "no mapping in /proc/self/smaps holds the array";
  if (thp_available()) {  // "hg" in VmFlags: advised MADV_HUGEPAGE
    EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
  }
  cgp::Framebuffer fb(2048, 2048, {.depth = true});
  EXPECT_EQ(reinterpret_cast<uintptr_t>(fb.rgba8()) % 64, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(fb.depth()) % 64, 0u);
}

TEST(ThreadPool, RunsEveryJobExactlyOnce) {
  EXPECT_GE(cgp::default_thread_count(), 1);
  for (int threads : {0, 1, 2, 3, 8}) {
    cgp::ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int round = 0; round < 50; ++round) {
      const int n = 1 + (round * 37) % 200;
      std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
      pool.parallel_for(n, [&](int i) { hits[static_cast<size_t>(i)].fetch_add(1); });
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1) << threads << " " << i;
    }
  }
}

// Batches back to back and after idle gaps: every job runs once, and the caller sees every
// job's plain (non-atomic) writes when parallel_for returns. Under ThreadSanitizer a missing
// happens-before between a job's write and the caller's read is reported as a race.
TEST(ThreadPool, BatchesBackToBackAndAfterIdleGaps) {
  const int cpus = cgp::default_thread_count();
  std::vector<int> counts{2, 3, cpus, cpus + 1};  // on 2 CPUs: 2 and 3 once each
  std::sort(counts.begin(), counts.end());
  counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
  for (int threads : counts) {
    if (threads < 2) continue;
    cgp::ThreadPool pool(threads);
    std::vector<int> out(64);
    for (int round = 0; round < 300; ++round) {
      if (round % 100 == 99) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const int n = 1 + round % 64;
      pool.parallel_for(n, [&](int i) { out[static_cast<size_t>(i)] = round * 64 + i; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(out[static_cast<size_t>(i)], round * 64 + i) << threads << " " << round;
    }
  }
}

TEST(ThreadPool, HomeRangesSplitTheJobsInOrder) {
  EXPECT_EQ(cgp::ThreadPool::home_begin(10, 3, 0), 0);
  EXPECT_EQ(cgp::ThreadPool::home_begin(10, 3, 1), 3);
  EXPECT_EQ(cgp::ThreadPool::home_begin(10, 3, 2), 6);
  EXPECT_EQ(cgp::ThreadPool::home_begin(10, 3, 3), 10);
  EXPECT_EQ(cgp::ThreadPool::home_begin(2, 4, 1), 0);  // more threads than jobs: empty ranges
  EXPECT_EQ(cgp::ThreadPool::home_begin(2, 4, 2), 1);
  EXPECT_EQ(cgp::ThreadPool::home_begin(0, 4, 4), 0);
  for (int n : {0, 1, 7, 1024, 1031})
    for (int T : {1, 2, 3, 16}) {
      EXPECT_EQ(cgp::ThreadPool::home_begin(n, T, T), n);
      for (int t = 0; t < T; ++t) {
        const int len = cgp::ThreadPool::home_begin(n, T, t + 1) - cgp::ThreadPool::home_begin(n, T, t);
        EXPECT_TRUE(len == n / T || len == n / T + 1) << n << " " << T << " " << t;
      }
    }
}

// Each thread runs its own range in ascending order; a thread whose range is done takes the others'
// jobs from their ends. Here the caller's range is slow: the first of its jobs that the caller
// runs waits (up to 10 s) until another thread has run one of the caller's jobs, which only
// stealing can do. (With more threads than cores the others may take the whole range before the
// caller starts: then it runs none of it.)
TEST(ThreadPool, IdleThreadsTakeTheRemainingJobsOfABusyOne) {
  for (int threads : {2, 3, 8}) {
    cgp::ThreadPool pool(threads);
    const int n = 40 * threads;
    const int caller_end = cgp::ThreadPool::home_begin(n, threads, 1);
    const std::thread::id caller = std::this_thread::get_id();
    std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
    std::atomic<bool> stolen{false};
    std::mutex m;
    std::vector<int> caller_own;  // the caller's jobs of its own range, in the order it ran them
    pool.parallel_for(n, [&](int i) {
      hits[static_cast<size_t>(i)].fetch_add(1);
      if (i >= caller_end) return;
      if (std::this_thread::get_id() != caller) {
        stolen = true;
        return;
      }
      {
        std::lock_guard<std::mutex> lock(m);
        caller_own.push_back(i);
        if (caller_own.size() > 1) return;  // waits once
      }
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!stolen && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    });
    for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1) << threads << " " << i;
    EXPECT_TRUE(stolen) << threads << " threads: no job of the busy caller's range was taken by another thread";
    // The owner takes its range from the front: 0, 1, 2 … until the thieves, from the back, met it.
    for (size_t k = 0; k < caller_own.size(); ++k) EXPECT_EQ(caller_own[k], static_cast<int>(k)) << threads;
    EXPECT_LT(caller_own.size(), static_cast<size_t>(caller_end)) << threads;
  }
}

TEST(FrameStats, JsonHasEveryCounterGroup) {
  cgp::FrameStats s;
  s.triangles_in = 12345;
  s.texture_calls[3] = 77;
  s.ms_vertex = 1.5;
  const std::string j = s.to_json();
  for (const char* key : {"\"triangles\"", "\"in\": 12345", "\"tiles64\"", "\"blocks16\"", "\"blocks4\"",
                          "\"quads\"", "\"helper_lanes\"", "\"fragments_passed_depth\"", "\"texture_calls\": [0, 0, 0, 77",
                          "\"vertex\": 1.5000"})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
  cgp::FrameStats t;
  t += s;
  t += s;
  EXPECT_EQ(t.triangles_in, 24690u);
  EXPECT_EQ(t.texture_calls[3], 154u);
}

// A clear skips the tiles that still hold exactly its values from an earlier clear, untouched
// since (the empty tiles of a repeated frame). Frames that move the drawing, change the clear
// values or write through a mutable accessor must still give what a new framebuffer gives.
TEST(Framebuffer, RepeatedClearKeepsOnlyTilesThatStillHoldIt) {
  using testutil::win;
  const int W = 200, H = 150;  // 4 x 3 tiles, the last column and row partial
  const int kTiles = 12;
  cgp::RasterState st;
  st.depth_test = true;
  const cgp::Framebuffer probe(W, H);
  const std::vector<testutil::Vertex> in_tile_11 = {win(probe, 70, 70, -0.5f), win(probe, 120, 72, -0.5f),
                                                    win(probe, 90, 110, -0.5f)};
  const std::vector<testutil::Vertex> in_tile_30 = {win(probe, 196, 2, 0.25f), win(probe, 199, 2, 0.25f),
                                                    win(probe, 198, 40, 0.25f)};
  struct Frame {
    cg::float4_t<float> color;
    float depth;
    const std::vector<testutil::Vertex>* tri;
  };
  const cg::float4_t<float> blue{0.25f, 0.5f, 0.75f, 1.0f}, red{1.0f, 0.0f, 0.0f, 1.0f};
  const Frame frames[] = {{blue, 0.5f, &in_tile_11}, {blue, 0.5f, &in_tile_11}, {blue, 0.5f, &in_tile_30},
                          {blue, 0.5f, &in_tile_30}, {red, 0.5f, &in_tile_30},  {red, 1.0f, &in_tile_30},
                          {red, 1.0f, nullptr},      {red, 1.0f, &in_tile_11}};
  // The tiles a frame must write: all of them the first time and after a change of the values;
  // else the one drawn in now and the one drawn in the frame before (frame 6 draws nothing: its
  // clear stays pending until the read writes it into every tile, so frame 7 writes one).
  const uint64_t want_written[] = {kTiles, 1, 2, 1, kTiles, kTiles, 0, 1};
  const auto draw = [&](cgp::Framebuffer& fb, const Frame& f, cgp::ThreadPool* pool) {
    fb.clear(f.color, f.depth);
    cgp::FrameStats s;
    if (f.tri) s = testutil::draw<testprog::FlatFP>(fb, st, *f.tri, {}, {}, cgp::LaneMode::Simd, pool);
    return s;
  };
  for (int threads : {0, 2, 3}) {
    cgp::ThreadPool pool(std::max(threads, 1));
    cgp::Framebuffer fb(W, H, {.depth = true, .float_color = true});
    for (size_t k = 0; k < std::size(frames); ++k) {
      const cgp::FrameStats s = draw(fb, frames[k], threads ? &pool : nullptr);
      cgp::Framebuffer fresh(W, H, {.depth = true, .float_color = true});
      (void)draw(fresh, frames[k], nullptr);
      const cgp::Framebuffer& read = fb;  // const reads: the tiles stay clean
      EXPECT_EQ(read.hash(), fresh.hash()) << threads << " threads, frame " << k;
      EXPECT_EQ(read.rgba32f_image(), fresh.rgba32f_image()) << k;
      if (frames[k].tri) {  // a frame without a draw leaves the clear pending (written on the read)
        EXPECT_EQ(s.clear_tiles_written, want_written[k]) << threads << " threads, frame " << k;
        EXPECT_EQ(s.clear_tiles_written + s.clear_tiles_kept, static_cast<uint64_t>(kTiles)) << k;
      }
    }
    // A write through a mutable accessor, in a tile no later frame draws in: the next clear to
    // the same values writes every tile again.
    fb.rgba8()[4 * (W * 0 + 3)] = 7;
    fb.depth()[W * 0 + 3] = 0.125f;
    const cgp::FrameStats s = draw(fb, frames[7], threads ? &pool : nullptr);
    EXPECT_EQ(s.clear_tiles_written, static_cast<uint64_t>(kTiles));
    EXPECT_EQ(std::as_const(fb).rgba8()[4 * 3], 255);
    EXPECT_EQ(std::as_const(fb).depth()[3], 1.0f);
    // A copy keeps the state: the same frame on it keeps the 11 empty tiles.
    cgp::Framebuffer copy = fb;
    const cgp::FrameStats c = draw(copy, frames[7], nullptr);
    EXPECT_EQ(c.clear_tiles_kept, static_cast<uint64_t>(kTiles - 1));
    EXPECT_EQ(std::as_const(copy).hash(), std::as_const(fb).hash());
  }
}
