// The draw call: vertex fetch -> vertex program -> primitive assembly -> culling -> clipping ->
// perspective divide and viewport -> fixed-point setup -> binning into 64x64 tiles -> tiles in
// parallel -> 16x16 and 4x4 blocks -> 2x2 quads -> perspective-correct interpolation -> fragment
// program -> depth test -> framebuffer.
//
// CONTRACT (programs/ codes against this header; extend it, do not break it):
//
// A vertex program VP is a struct with
//     struct Uniforms { ... };                      // plain floats, cg::float4x4_t<float> …
//     template <class L> struct Input  { ...;  static constexpr auto bindings(); };
//     template <class L> struct Output { ...;  static constexpr auto bindings(); };
//     template <class L> static Output<L> main(const Input<L>&, const Uniforms&);
// A fragment program FP is a struct with
//     struct Uniforms { ... };                      // sampler handles, colours …
//     template <class L> struct Input { ...; static constexpr auto bindings(); };
//     template <class L, class Ctx> static cg::float4_t<L> main(const Input<L>&, const Uniforms&, Ctx&);
// bindings() returns a std::tuple of cg::bind(&S::member, cg::Semantic::X, "name"). The vertex
// Output must bind POSITION (clip space, float4). Each fragment Input binding must match a vertex
// Output binding of the same semantic with at least as many components (checked at compile time);
// only those are interpolated (perspective-correct). Ctx offers
//     template <class V> void record(const char* name, const V& value);   // value: L or float2/3/4_t<L>
// which stores a program value for --dump when dumping is on and compiles to nothing otherwise.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cg_types.h"

namespace cgp {

/// Every error the pipeline reports: one line, naming the input.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Topology : uint8_t { Triangles, TriangleStrip, TriangleFan, Quads, QuadStrip };
enum class CullFace : uint8_t { None, Back, Front, FrontAndBack };
enum class FrontFace : uint8_t { CCW, CW };
enum class CompareFunc : uint8_t { Never, Less, Equal, LEqual, Greater, NotEqual, GEqual, Always };
enum class LaneMode : uint8_t { Scalar, Simd };  ///< fragment lanes: the reference, or the fast path

inline constexpr int kMaxFramebufferSize = 16384;
inline constexpr uint32_t kPrimitiveRestart = 0xFFFFFFFFu;

struct Viewport {  ///< glViewport + glDepthRange; width = height = 0 means the whole framebuffer
  int x = 0, y = 0, width = 0, height = 0;
  float depth_near = 0.0f, depth_far = 1.0f;
};

struct RasterState {
  Topology topology = Topology::Triangles;
  CullFace cull = CullFace::None;
  FrontFace front = FrontFace::CCW;
  bool depth_test = false;
  CompareFunc depth_func = CompareFunc::Less;
  bool depth_write = true;
  Viewport viewport{};
};

struct FramebufferFormat {
  bool depth = false;        ///< allocate a 32-bit float depth buffer
  bool float_color = false;  ///< also keep an RGBA32F colour buffer (unclamped program output)
};

namespace detail {
/// Blocks of this size or more are aligned to it and offered to the kernel as transparent huge
/// pages (advise_huge_pages).
inline constexpr size_t kHugePageBytes = size_t(2) << 20;
/// madvise(MADV_HUGEPAGE) on Linux, nothing elsewhere; a refusal (THP off, or no such call) only
/// leaves the block on small pages. Defined in framebuffer.cpp.
void advise_huge_pages(void* p, size_t bytes) noexcept;

/// Cache-line-aligned storage for the framebuffer planes and a draw's arrays. With the plane
/// 64-byte aligned, a 64-pixel tile row owns whole cache lines (Framebuffer::pitch() is a
/// multiple of 16 pixels), so threads rendering neighbouring tiles never write the same line
/// (malloc's large blocks are only 16-byte aligned, which made every tile row share two lines
/// with its neighbours).
///
/// kHugePages (a draw's vertex outputs and setup arrays): blocks of 2 MiB or more are 2 MiB
/// aligned and advised as huge pages, so that first touching the 1 GB of set-up triangles of a
/// 4-million-triangle draw takes 512 page faults instead of 262144 (a quarter of that draw's time
/// on the development VM went to page faults). The framebuffer planes stay on small pages: on
/// huge pages the Chapter 8 scenes at 2048² ran up to 4 % slower (specular wall, torus) and at
/// best 2 % faster (wall, cube map), one thread pinned, side by side.
template <class T, bool kHugePages = false>
struct CacheAlignedAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = CacheAlignedAllocator<U, kHugePages>;
  };
  static constexpr std::align_val_t kAlign{64};
  CacheAlignedAllocator() = default;
  template <class U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U, kHugePages>&) noexcept {}  // NOLINT: rebinding
  static std::align_val_t alignment(size_t n) {
    return kHugePages && n >= kHugePageBytes / sizeof(T) ? std::align_val_t{kHugePageBytes} : kAlign;
  }
  T* allocate(size_t n) {
    if (n > static_cast<size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    void* p = ::operator new(n * sizeof(T), alignment(n));
    if (alignment(n) != kAlign) advise_huge_pages(p, n * sizeof(T));
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) noexcept { ::operator delete(p, alignment(n)); }
  /// Elements are left uninitialised: a new plane is never read before a clear has written it
  /// (Framebuffer's constructor records one), and leaving it untouched saves a pass over memory
  /// and lets the pages be first touched by the threads that render them.
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  template <class U>
  bool operator==(const CacheAlignedAllocator<U, kHugePages>&) const noexcept { return true; }
};
/// A draw's large arrays: CacheAlignedAllocator on huge pages.
template <class T>
using LargeArrayAllocator = CacheAlignedAllocator<T, true>;

/// Screen tiles (binning, rasterization jobs, and the framebuffer's per-tile clear state).
inline constexpr int kTileSize = 64;
inline constexpr int kTileShift = 6;
static_assert(kTileSize == 1 << kTileShift);

/// The values a clear writes: RGBA8 colour, RGBA32F colour and depth.
struct ClearValue {
  uint8_t rgba8[4] = {0, 0, 0, 0};
  float rgba32f[4] = {0, 0, 0, 0};
  float depth = 1.0f;
  /// The same bits in every field (a NaN colour compares equal to itself).
  bool same_bits(const ClearValue& o) const { return std::memcmp(this, &o, sizeof *this) == 0; }
};
static_assert(sizeof(ClearValue) == 24, "ClearValue has no padding (same_bits compares its bytes)");
/// The planes of a framebuffer as a draw writes them, and the clear the draw must write first
/// (null when none is pending). Only Pipeline::draw uses this (pipeline_impl.h).
struct DrawTarget {
  uint8_t* rgba8;
  float* rgba32f;  ///< null without a float colour buffer
  float* depth;    ///< null without a depth buffer
  const ClearValue* clear;
  /// Per tile (row-major, kTileSize squares): 1 when every plane of the tile still holds the
  /// values of `clear` from an earlier clear, written by nothing since, so that the pending clear
  /// need not be written there again. The draw keeps it up to date: 0 for every tile it shades.
  uint8_t* clean;
};
struct FramebufferDraw;
}  // namespace detail

/// Rows are stored bottom-up as GL window coordinates: row 0 is y = 0, the bottom of the image.
/// In every plane pixel (x, y) is at index y * pitch() + x: the rows are pitch() >= width()
/// pixels apart, an odd number of 64-byte cache lines (for RGBA8 and depth). Rows a power of
/// two of bytes apart (widths 1024, 2048) put a 64x64 tile's rows in the same few sets of the
/// L1 cache, where they evict each other: 1–6 % of the Chapter 8 scenes' frame time at 1024² and
/// 2048² on the development VM's Zen 5 (bench/README.md). The *_image() copies are packed.
class Framebuffer {
 public:
  /// Throws cgp::Error for sizes < 1 or > kMaxFramebufferSize.
  Framebuffer(int width, int height, FramebufferFormat format = {});
  int width() const;
  int height() const;
  int pitch() const;  ///< pixels from one row of a plane to the next
  /// The pitch for a width: the width rounded up to a multiple of 16 pixels, and 16 more where
  /// that is an even number of 16-pixel (64-byte) cache lines.
  static int pitch_for(int width);
  const FramebufferFormat& format() const;
  Framebuffer(const Framebuffer&);
  Framebuffer& operator=(const Framebuffer&);
  Framebuffer(Framebuffer&&) noexcept = default;
  Framebuffer& operator=(Framebuffer&&) noexcept = default;
  /// glClear: colour (0..1, clamped and rounded to RGBA8), depth. The clear is recorded, not
  /// written: the next draw writes it tile by tile, in parallel and just before the tile is
  /// shaded, and any access to the planes below writes it first (a new framebuffer starts with
  /// a recorded clear to 0 and depth 1). What is read is the same either way.
  void clear(const cg::float4_t<float>& color, float depth = 1.0f);
  /// The planes. Each access first writes a pending clear, so concurrent first reads of a
  /// framebuffer just cleared need a lock (as clear and draw, which need exclusive access).
  /// Writes through a pointer from the non-const accessors must be done before the next clear
  /// or draw (each such access marks every tile written, so a later clear rewrites them all).
  const uint8_t* rgba8() const;     ///< pitch * height * 4 (pixel (x, y) at 4 * (y * pitch + x))
  uint8_t* rgba8();
  const float* depth() const;       ///< null without a depth buffer
  const float* rgba32f() const;     ///< null without a float colour buffer
  uint64_t hash() const;            ///< FNV-1a of colour (and depth when present)
  float* depth();                   ///< null without a depth buffer
  float* rgba32f();                 ///< null without a float colour buffer
  /// Packed copies of the planes: width * height pixels, row by row (empty without the plane).
  std::vector<uint8_t> rgba8_image() const;
  std::vector<float> depth_image() const;
  std::vector<float> rgba32f_image() const;

 private:
  friend struct detail::FramebufferDraw;
  void resolve() const;  ///< writes a pending clear into every plane
  void touch();          ///< resolve(), and the caller may write: no tile is clean
  int width_ = 0, height_ = 0, pitch_ = 0;
  FramebufferFormat format_{};
  // Mutable: a pending clear is written on first access, also through the const accessors.
  mutable std::vector<uint8_t, detail::CacheAlignedAllocator<uint8_t>> rgba8_;
  mutable std::vector<float, detail::CacheAlignedAllocator<float>> depth_;
  mutable std::vector<float, detail::CacheAlignedAllocator<float>> rgba32f_;
  mutable bool pending_ = true;
  detail::ClearValue clear_{};
  /// Per tile: 1 while the tile holds clean_value_ in every plane, written since by no draw and
  /// through no mutable accessor (a clear to the same values then skips it). A repeated frame's
  /// empty tiles are not written again; 2048 x 2048 RGBA8 + depth is 32 MiB a clear.
  mutable std::vector<uint8_t> tile_clean_;
  mutable detail::ClearValue clean_value_{};
};

namespace detail {
struct FramebufferDraw {
  /// The planes without writing a pending clear, which the caller takes over (it must write it
  /// into every tile).
  static DrawTarget take(Framebuffer& fb) {
    const bool pending = fb.pending_;
    fb.pending_ = false;
    if (pending && !fb.clean_value_.same_bits(fb.clear_)) {  // clean tiles hold other values
      std::fill(fb.tile_clean_.begin(), fb.tile_clean_.end(), uint8_t{0});
      fb.clean_value_ = fb.clear_;
    }
    return {fb.rgba8_.data(), fb.rgba32f_.empty() ? nullptr : fb.rgba32f_.data(),
            fb.depth_.empty() ? nullptr : fb.depth_.data(), pending ? &fb.clear_ : nullptr, fb.tile_clean_.data()};
  }
};
}  // namespace detail

/// Named per-pixel float buffers filled during a draw: interpolated varyings (by the fragment
/// Input's binding name) and values a program records. Rows bottom-up like the framebuffer.
struct DumpBuffers {
  std::vector<std::string> requested;  ///< names to capture; "depth" is taken from the depth buffer
  struct Buffer {
    std::string name;
    int components = 0;
    std::vector<float> data;  ///< width * height * components, 0 where nothing was drawn
  };
  std::vector<Buffer> buffers;  ///< filled by draws, in the order first seen
};

/// Counters for one frame (summed over draws); to_json() prints them.
struct FrameStats {
  uint64_t triangles_in = 0, triangles_culled = 0, triangles_clipped = 0, triangles_degenerate = 0,
           triangles_nonfinite = 0;
  /// Triangles wholly outside one view-volume plane (trivially rejected before clipping), and
  /// triangles whose index referred past the vertex array (dropped, never read).
  uint64_t triangles_outside = 0, triangles_bad_index = 0;
  uint64_t draws = 0;
  uint64_t tiles_empty = 0, tiles_partial = 0, tiles_full = 0;
  /// With a pending clear: tiles it was written into, and tiles that still held exactly its
  /// values from an earlier clear, untouched since, and were left as they were.
  uint64_t clear_tiles_written = 0, clear_tiles_kept = 0;
  /// 16x16 blocks per triangle: outside it, behind the depths already stored (every pixel would
  /// fail a Less / LEqual test: skipped), partly or wholly covered.
  uint64_t blocks16_empty = 0, blocks16_hidden = 0, blocks16_partial = 0, blocks16_full = 0;
  uint64_t blocks4_empty = 0, blocks4_partial = 0, blocks4_full = 0;
  uint64_t quads = 0, fragments_shaded = 0, helper_lanes = 0, fragments_passed_depth = 0;
  uint64_t texture_calls[8] = {}, texel_fetches[8] = {};
  double ms_vertex = 0, ms_setup_bin = 0, ms_raster_shade = 0;  ///< wall clock per stage
  /// CPU time of the thread that called draw, over the whole draw: all of the draw's work when it
  /// runs inline (0 or 1 threads), unaffected by time spent preempted on a shared machine.
  double ms_caller_cpu = 0;
  std::string to_json() const;
  FrameStats& operator+=(const FrameStats& o);
};

/// Worker threads for tiles. threads = 0 runs everything inline on the caller's thread.
class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int threads() const;
  /// Run job(i) for i in [0, count) on the workers (and the caller); returns when all are done.
  /// Jobs must not throw. Not reentrant: one parallel_for at a time per pool.
  ///
  /// Scheduling: thread t (0 = the caller, 1 … threads() − 1 the workers, the same threads from
  /// call to call) owns the home range home_begin(count, threads(), t) … home_begin(count,
  /// threads(), t + 1) − 1 and runs it in ascending order; a thread whose range is done takes
  /// the remaining jobs of the others one at a time from their ends. So a caller that puts related jobs at related indices
  /// gets them on the same thread from one call to the next (the tiles of a frame: their
  /// framebuffer lines stay in that core's cache), and no thread waits while another has work.
  template <class F> void parallel_for(int count, F&& job);
  /// The first job of thread t's home range (t = threads(): count); 0 … count in t.
  static int home_begin(int count, int threads, int t);

  // Implementation. threads() = number of threads that execute jobs, the caller included:
  // threads - 1 workers are started; 0 and 1 both run every job inline on the caller.
 private:
  using JobFn = void (*)(void* ctx, int index);
  void run_batch(int count, JobFn fn, void* ctx);
  void worker_loop(int t);
  void run_jobs(int t, JobFn fn, void* ctx);
  /// One thread's home range, front (next job) and back (one past the last) packed in one word
  /// (front in the low half) so that the owner taking the front and a thief taking the back
  /// never both take the last job; on its own cache line, written per job by its owner.
  struct alignas(64) Range {
    std::atomic<uint64_t> fb{0};
  };
  /// The next job of thread t's range (its front; from_back: its last), or −1 when it is empty.
  int take(int t, bool from_back);
  int threads_ = 0;
  std::vector<std::thread> workers_;
  std::unique_ptr<Range[]> ranges_;  // threads_ entries (none when inline)
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  uint64_t generation_ = 0;  // bumped per batch (guarded by mutex_)
  bool stop_ = false;
  JobFn fn_ = nullptr;
  void* ctx_ = nullptr;
  int busy_ = 0;  // workers still inside the current batch (guarded by mutex_)
};
int default_thread_count();  ///< std::thread::hardware_concurrency(), at least 1

/// A draw with at least this many vertices runs its vertex program over the pool: its vertices in
/// consecutive parts of at least kVertexPartMin (at most 4 per thread; each vertex's output has
/// its own slot, so the result is the same for any thread count); a smaller one on the caller,
/// where waking the pool would cost more than it saves. The torus's 1,680 vertices take 0.1 ms
/// on one thread; a round trip of the pool, whose threads sleep between batches, 22–27 µs on the
/// 2-core machine (BM_PoolRoundTrip, bench/README.md).
inline constexpr size_t kParallelVertexMin = 1024;
inline constexpr size_t kVertexPartMin = 256;
/// A draw of at least this many triangles (counted before clipping) is set up and binned over
/// the pool: its triangles in consecutive parts of at least kSetupPartMin (at most 4 per thread),
/// each part clipped, set up and binned on its own, then merged so that every tile lists its
/// triangles in submission order, as a draw set up on the caller does. (The torus's 1,680
/// triangles take 0.15–0.19 ms on one thread; over the pool they take two round trips.)
inline constexpr size_t kParallelSetupMin = 1024;
inline constexpr size_t kSetupPartMin = 256;

struct DrawOptions {
  ThreadPool* pool = nullptr;  ///< null: inline
  LaneMode lanes = LaneMode::Simd;
  FrameStats* stats = nullptr;  ///< counters are added to it when not null
  DumpBuffers* dumps = nullptr; ///< captures requested buffers when not null
  /// With a Less or LEqual depth test, skip a triangle's 16x16 blocks that lie wholly behind the
  /// depths already stored there (the image is the same; off only to compare, as the tests do).
  bool depth_bounds = true;
  /// For fragment programs that declare a kLodInput (pipeline/raster.h): shade the live pixels of
  /// partly live 4x4 blocks as lanes of single pixels, without helper lanes (the image is the same;
  /// off only to compare).
  bool pixel_lanes = true;
  /// Coverage and barycentric weights in 32-bit integers where every value fits (small
  /// triangles; pipeline/raster.h), else in 64 (the image is the same; off only to compare).
  bool narrow_edges = true;
};

/// What an instantiated pipeline does (`cgpipe run … --explain`).
struct Explanation {
  std::vector<std::string> stages;          ///< stages on, in order
  std::vector<std::string> varyings;        ///< interpolated varyings: "name (TEXCOORD1, 3 floats)"
  int interpolated_floats = 0;
  std::vector<std::string> buffers;         ///< "color RGBA8 400x400", "depth D32F 400x400"
  std::string lanes;                        ///< "Simd (16 lanes)" or "Scalar (4 lanes, reference)"
  int lane_width = 0;                       ///< fragments per fragment-program call
  std::vector<std::string> texture_units;   ///< filled by the program layer: "unit 0 normalMap: …"
  std::string to_text() const;
  std::string to_json() const;
};

/// One pipeline per program pair, specialised at compile time.
template <class VP, class FP>
class Pipeline {
 public:
  using VertexIn = typename VP::template Input<float>;
  static Explanation explain(const RasterState&, const Framebuffer&);
  static Explanation explain(const RasterState&, const Framebuffer&, LaneMode lanes);
  /// Draw vertices (or, when `indices` is not empty, the indexed vertices with kPrimitiveRestart
  /// ending a strip/fan). NaN/Inf positions drop their triangles (counted); never throws on data.
  static void draw(Framebuffer& fb, const RasterState& state, std::span<const VertexIn> vertices,
                   std::span<const uint32_t> indices, const typename VP::Uniforms& vu,
                   const typename FP::Uniforms& fu, const DrawOptions& options);
};

}  // namespace cgp

#include "thread_pool.h"    // ThreadPool::parallel_for
#include "pipeline_impl.h"  // Pipeline<VP, FP>
