// Non-template parts of the pipeline: Framebuffer, ThreadPool, FrameStats and Explanation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "pipeline.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace cgp {

void detail::advise_huge_pages(void* p, size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // p is kHugePageBytes aligned; only whole huge pages can be huge.
  const size_t whole = bytes & ~(kHugePageBytes - 1);
  if (whole) (void)madvise(p, whole, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// ---- Framebuffer -------------------------------------------------------------------------------
Framebuffer::Framebuffer(int width, int height, FramebufferFormat format)
    : width_(width), height_(height), pitch_(pitch_for(width)), format_(format) {
  if (width < 1 || height < 1 || width > kMaxFramebufferSize || height > kMaxFramebufferSize)
    throw Error("framebuffer size " + std::to_string(width) + "x" + std::to_string(height) +
                " is invalid: each side must be 1.." + std::to_string(kMaxFramebufferSize));
  const size_t n = static_cast<size_t>(pitch_) * static_cast<size_t>(height);
  // Uninitialised (CacheAlignedAllocator); the recorded clear_ (0, depth 1) is written first.
  rgba8_.resize(n * 4);
  if (format.depth) depth_.resize(n);
  if (format.float_color) rgba32f_.resize(n * 4);
  const size_t tiles_x = static_cast<size_t>((width + detail::kTileSize - 1) >> detail::kTileShift);
  const size_t tiles_y = static_cast<size_t>((height + detail::kTileSize - 1) >> detail::kTileShift);
  tile_clean_.assign(tiles_x * tiles_y, 0);  // nothing written yet
}
Framebuffer::Framebuffer(const Framebuffer& o)
    : width_(o.width_), height_(o.height_), pitch_(o.pitch_), format_(o.format_), pending_(false), clear_(o.clear_) {
  o.resolve();  // copy written values, never uninitialised planes (only the rows' padding, never read)
  rgba8_ = o.rgba8_;
  depth_ = o.depth_;
  rgba32f_ = o.rgba32f_;
  tile_clean_ = o.tile_clean_;
  clean_value_ = o.clean_value_;
}
Framebuffer& Framebuffer::operator=(const Framebuffer& o) {
  if (this != &o) *this = Framebuffer(o);
  return *this;
}
int Framebuffer::width() const { return width_; }
int Framebuffer::height() const { return height_; }
int Framebuffer::pitch() const { return pitch_; }
int Framebuffer::pitch_for(int width) {
  const int p = (std::max(width, 1) + 15) & ~15;
  return (p / 16) % 2 == 0 ? p + 16 : p;
}

namespace {
/// Rows [0, h) of w pixels of C values each, from a plane of `pitch` pixels a row, packed.
template <class T>
std::vector<T> packed(const T* plane, int w, int h, int pitch, int C) {
  std::vector<T> out;
  if (plane == nullptr) return out;
  out.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(C));
  for (int y = 0; y < h; ++y)
    std::memcpy(out.data() + static_cast<size_t>(y) * w * C, plane + static_cast<size_t>(y) * pitch * C,
                sizeof(T) * static_cast<size_t>(w) * C);
  return out;
}
}  // namespace

std::vector<uint8_t> Framebuffer::rgba8_image() const { return packed(rgba8(), width_, height_, pitch_, 4); }
std::vector<float> Framebuffer::depth_image() const { return packed(depth(), width_, height_, pitch_, 1); }
std::vector<float> Framebuffer::rgba32f_image() const { return packed(rgba32f(), width_, height_, pitch_, 4); }
const FramebufferFormat& Framebuffer::format() const { return format_; }
const uint8_t* Framebuffer::rgba8() const { return resolve(), rgba8_.data(); }
uint8_t* Framebuffer::rgba8() { return touch(), rgba8_.data(); }
const float* Framebuffer::depth() const { return resolve(), depth_.empty() ? nullptr : depth_.data(); }
float* Framebuffer::depth() { return touch(), depth_.empty() ? nullptr : depth_.data(); }
const float* Framebuffer::rgba32f() const { return resolve(), rgba32f_.empty() ? nullptr : rgba32f_.data(); }
float* Framebuffer::rgba32f() { return touch(), rgba32f_.empty() ? nullptr : rgba32f_.data(); }

void Framebuffer::clear(const cg::float4_t<float>& color, float depth) {
  const float c[4] = {color.x, color.y, color.z, color.w};
  for (int i = 0; i < 4; ++i) {
    clear_.rgba8[i] = detail::to_unorm8(c[i]);
    clear_.rgba32f[i] = c[i];
  }
  // glClearDepth clamps to [0, 1]; NaN clears to 0 like the colour conversion.
  clear_.depth = std::isnan(depth) ? 0.0f : std::clamp(depth, 0.0f, 1.0f);
  pending_ = true;
}

void Framebuffer::resolve() const {
  if (!pending_) return;
  for (size_t i = 0; i < rgba8_.size(); i += 4) std::memcpy(&rgba8_[i], clear_.rgba8, 4);
  for (size_t i = 0; i < rgba32f_.size(); i += 4) std::memcpy(&rgba32f_[i], clear_.rgba32f, sizeof clear_.rgba32f);
  std::fill(depth_.begin(), depth_.end(), clear_.depth);
  pending_ = false;
  std::fill(tile_clean_.begin(), tile_clean_.end(), uint8_t{1});
  clean_value_ = clear_;
}

void Framebuffer::touch() {
  resolve();
  std::fill(tile_clean_.begin(), tile_clean_.end(), uint8_t{0});
}

uint64_t Framebuffer::hash() const {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  };
  resolve();
  // The pixels row by row (not the padding): the hash of the packed planes.
  const size_t w = static_cast<size_t>(width_), p = static_cast<size_t>(pitch_);
  for (int y = 0; y < height_; ++y) mix(rgba8_.data() + 4 * p * static_cast<size_t>(y), 4 * w);
  if (!depth_.empty())
    for (int y = 0; y < height_; ++y) mix(depth_.data() + p * static_cast<size_t>(y), w * sizeof(float));
  return h;
}

// ---- ThreadPool --------------------------------------------------------------------------------
ThreadPool::ThreadPool(int threads) : threads_(std::max(0, threads)) {
  if (threads_ > 1) ranges_ = std::make_unique<Range[]>(static_cast<size_t>(threads_));
  for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { worker_loop(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

int ThreadPool::threads() const { return threads_; }

int ThreadPool::home_begin(int count, int threads, int t) {
  return static_cast<int>(static_cast<int64_t>(count) * t / std::max(1, threads));
}

namespace {
constexpr uint64_t pack_range(uint32_t front, uint32_t back) { return uint64_t{back} << 32 | front; }
}  // namespace

// Relaxed: the CAS on the one word is what makes each job taken once; the jobs' inputs were
// published by the mutex that started the batch, and their results are published by the one
// that ends it.
int ThreadPool::take(int t, bool from_back) {
  std::atomic<uint64_t>& fb = ranges_[static_cast<size_t>(t)].fb;
  uint64_t v = fb.load(std::memory_order_relaxed);
  for (;;) {
    const auto front = static_cast<uint32_t>(v), back = static_cast<uint32_t>(v >> 32);
    if (front >= back) return -1;
    const uint64_t rest = from_back ? pack_range(front, back - 1) : pack_range(front + 1, back);
    if (fb.compare_exchange_weak(v, rest, std::memory_order_relaxed)) return static_cast<int>(from_back ? back - 1 : front);
  }
}

void ThreadPool::run_jobs(int t, JobFn fn, void* ctx) {
  for (int i; (i = take(t, false)) >= 0;) fn(ctx, i);
  // Then the others' remaining jobs, from their ends (the jobs their owners would reach last),
  // the next thread's first: until every range is empty.
  for (int k = 1; k < threads_; ++k) {
    const int victim = (t + k) % threads_;
    for (int i; (i = take(victim, true)) >= 0;) fn(ctx, i);
  }
}

void ThreadPool::run_batch(int count, JobFn fn, void* ctx) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = fn;
    ctx_ = ctx;
    for (int t = 0; t < threads_; ++t)
      ranges_[static_cast<size_t>(t)].fb.store(
          pack_range(static_cast<uint32_t>(home_begin(count, threads_, t)),
                     static_cast<uint32_t>(home_begin(count, threads_, t + 1))),
          std::memory_order_relaxed);
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_cv_.notify_all();
  run_jobs(0, fn, ctx);  // the caller works too
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [this] { return busy_ == 0; });
}

void ThreadPool::worker_loop(int t) {
  uint64_t seen = 0;
  for (;;) {
    JobFn fn;
    void* ctx;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      fn = fn_;
      ctx = ctx_;
    }
    run_jobs(t, fn, ctx);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--busy_ == 0) done_cv_.notify_one();
    }
  }
}

int default_thread_count() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

// ---- FrameStats --------------------------------------------------------------------------------
FrameStats& FrameStats::operator+=(const FrameStats& o) {
  triangles_in += o.triangles_in;
  triangles_culled += o.triangles_culled;
  triangles_clipped += o.triangles_clipped;
  triangles_degenerate += o.triangles_degenerate;
  triangles_nonfinite += o.triangles_nonfinite;
  triangles_outside += o.triangles_outside;
  triangles_bad_index += o.triangles_bad_index;
  draws += o.draws;
  tiles_empty += o.tiles_empty;
  tiles_partial += o.tiles_partial;
  tiles_full += o.tiles_full;
  clear_tiles_written += o.clear_tiles_written;
  clear_tiles_kept += o.clear_tiles_kept;
  blocks16_empty += o.blocks16_empty;
  blocks16_hidden += o.blocks16_hidden;
  blocks16_partial += o.blocks16_partial;
  blocks16_full += o.blocks16_full;
  blocks4_empty += o.blocks4_empty;
  blocks4_partial += o.blocks4_partial;
  blocks4_full += o.blocks4_full;
  quads += o.quads;
  fragments_shaded += o.fragments_shaded;
  helper_lanes += o.helper_lanes;
  fragments_passed_depth += o.fragments_passed_depth;
  for (int i = 0; i < 8; ++i) {
    texture_calls[i] += o.texture_calls[i];
    texel_fetches[i] += o.texel_fetches[i];
  }
  ms_vertex += o.ms_vertex;
  ms_setup_bin += o.ms_setup_bin;
  ms_raster_shade += o.ms_raster_shade;
  ms_caller_cpu += o.ms_caller_cpu;
  return *this;
}

namespace {
std::string json_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      r += '\\';
      r += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      r += buf;
    } else {
      r += c;
    }
  }
  return r;
}
std::string json_double(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}
std::string json_strings(const std::vector<std::string>& v) {
  std::string r = "[";
  for (size_t i = 0; i < v.size(); ++i) r += (i ? ", \"" : "\"") + json_escape(v[i]) + "\"";
  return r + "]";
}
}  // namespace

std::string FrameStats::to_json() const {
  std::ostringstream o;
  auto arr = [](const uint64_t* a) {
    std::string r = "[";
    for (int i = 0; i < 8; ++i) r += (i ? ", " : "") + std::to_string(a[i]);
    return r + "]";
  };
  o << "{\n"
    << "  \"draws\": " << draws << ",\n"
    << "  \"triangles\": {\"in\": " << triangles_in << ", \"culled\": " << triangles_culled
    << ", \"outside\": " << triangles_outside << ", \"clipped\": " << triangles_clipped
    << ", \"degenerate\": " << triangles_degenerate << ", \"nonfinite\": " << triangles_nonfinite
    << ", \"bad_index\": " << triangles_bad_index << "},\n"
    << "  \"tiles64\": {\"empty\": " << tiles_empty << ", \"partial\": " << tiles_partial
    << ", \"full\": " << tiles_full << "},\n"
    << "  \"clear_tiles\": {\"written\": " << clear_tiles_written << ", \"kept\": " << clear_tiles_kept << "},\n"
    << "  \"blocks16\": {\"empty\": " << blocks16_empty << ", \"hidden\": " << blocks16_hidden
    << ", \"partial\": " << blocks16_partial
    << ", \"full\": " << blocks16_full << "},\n"
    << "  \"blocks4\": {\"empty\": " << blocks4_empty << ", \"partial\": " << blocks4_partial
    << ", \"full\": " << blocks4_full << "},\n"
    << "  \"quads\": " << quads << ",\n"
    << "  \"fragments_shaded\": " << fragments_shaded << ",\n"
    << "  \"helper_lanes\": " << helper_lanes << ",\n"
    << "  \"fragments_passed_depth\": " << fragments_passed_depth << ",\n"
    << "  \"texture_calls\": " << arr(texture_calls) << ",\n"
    << "  \"texel_fetches\": " << arr(texel_fetches) << ",\n"
    << "  \"ms\": {\"vertex\": " << json_double(ms_vertex) << ", \"setup_bin\": " << json_double(ms_setup_bin)
    << ", \"raster_shade\": " << json_double(ms_raster_shade) << ", \"caller_cpu\": " << json_double(ms_caller_cpu)
    << "}\n"
    << "}";
  return o.str();
}

// ---- Explanation -------------------------------------------------------------------------------
std::string Explanation::to_text() const {
  std::ostringstream o;
  o << "stages:\n";
  for (size_t i = 0; i < stages.size(); ++i) o << "  " << (i + 1) << ". " << stages[i] << "\n";
  o << "interpolated varyings (" << interpolated_floats << " floats):\n";
  if (varyings.empty()) o << "  (none)\n";
  for (const auto& v : varyings) o << "  " << v << "\n";
  o << "buffers:\n";
  for (const auto& b : buffers) o << "  " << b << "\n";
  o << "fragment lanes: " << lanes << "\n";
  if (!texture_units.empty()) {
    o << "texture units:\n";
    for (const auto& t : texture_units) o << "  " << t << "\n";
  }
  return o.str();
}

std::string Explanation::to_json() const {
  std::ostringstream o;
  o << "{\"stages\": " << json_strings(stages) << ", \"varyings\": " << json_strings(varyings)
    << ", \"interpolated_floats\": " << interpolated_floats << ", \"buffers\": " << json_strings(buffers)
    << ", \"lanes\": \"" << json_escape(lanes) << "\", \"lane_width\": " << lane_width
    << ", \"texture_units\": " << json_strings(texture_units) << "}";
  return o.str();
}

}  // namespace cgp
