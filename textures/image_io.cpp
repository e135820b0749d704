// Image reading and writing through OpenImageIO (the only file of cgpipe that includes it).
//
// Writers: encode in memory with the ImageOutput chosen from the FINAL name's extension, write the
// bytes to "<dir>/.<name>.XXXXXX.tmp" (mkstemps), then rename() it over the destination; on any
// failure the temporary file is removed and the destination is left as it was.
//
// Built with CGPIPE_IMAGE_IO=OFF (CGPIPE_HAVE_OIIO 0: a static build for a machine without
// OpenImageIO, e.g. the thread-scaling bench), every reader and writer throws Error naming the file
// and the option; the temporary-file registry is the same either way.
#include "textures/image_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef CGPIPE_HAVE_OIIO
#define CGPIPE_HAVE_OIIO 1
#endif
#if CGPIPE_HAVE_OIIO
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#endif

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <utility>

namespace tex {

namespace {

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  for (size_t p; (p = s.find('\n')) != std::string::npos;) s.replace(p, 1, "; ");
  return s.empty() ? std::string("unknown error") : s;
}

[[noreturn]] void read_error(const std::string& path, const std::string& why) {
  throw Error("cannot read image '" + path + "': " + one_line(why));
}
[[noreturn]] void write_error(const std::string& path, const std::string& why) {
  throw Error("cannot write image '" + path + "': " + one_line(why));
}

// ---- the temporary-file registry (for a hard interrupt) ----------------------------------------
constexpr int kTempSlots = 64;
constexpr size_t kTempPathMax = 4096;
/// A slot is free (0), being filled or cleared (1), or holds a path (2).
std::atomic<int> g_temp_state[kTempSlots];
char g_temp_path[kTempSlots][kTempPathMax];

#if CGPIPE_HAVE_OIIO
/// Removes the temporary on scope exit unless released, and keeps it registered meanwhile.
struct TemporaryGuard {
  std::string path;
  bool armed = true;
  explicit TemporaryGuard(std::string p) : path(std::move(p)) { register_temporary(path); }
  ~TemporaryGuard() {
    if (armed) std::remove(path.c_str());
    unregister_temporary(path);
  }
  TemporaryGuard(const TemporaryGuard&) = delete;
  TemporaryGuard& operator=(const TemporaryGuard&) = delete;
};

/// Writes all of `bytes` to a new temporary file beside `path` and renames it over `path`.
void commit_bytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  namespace fs = std::filesystem;
  const fs::path dest(path);
  const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  std::string tmp_name(".");  // built by appending: GCC 12 warns falsely on "." + string
  tmp_name.append(dest.filename().string()).append(".XXXXXX.tmp");
  std::string tmp = (dir / tmp_name).string();
  const int fd = mkstemps(tmp.data(), 4);
  if (fd < 0) write_error(path, "cannot create a temporary file in '" + dir.string() + "': " + std::strerror(errno));
  TemporaryGuard guard(tmp);  // removed on any failure below
  auto fail = [&](const std::string& why) { write_error(path, why); };
  fchmod(fd, 0644);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const std::string why = std::strerror(w < 0 ? errno : EIO);
      ::close(fd);
      fail(why);
    }
    done += static_cast<size_t>(w);
  }
  if (::close(fd) != 0) fail(std::strerror(errno));
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(std::strerror(errno));
  guard.armed = false;
}

/// Encodes `spec` from `data` (type `type`, interleaved, rows top first unless bottom_up) in the
/// format of `path`'s extension into memory (an OpenImageIO IOProxy), then commits the bytes. The
/// encoder never touches the disk, so every disk error is seen by commit_bytes (OpenImageIO's PNG
/// writer does not report a short write to a file).
void write_atomic(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type, const void* data,
                  bool bottom_up) {
  if (std::filesystem::path(path).filename().empty()) write_error(path, "no file name");
  auto out = OIIO::ImageOutput::create(path);
  if (!out) write_error(path, OIIO::geterror());
  if (!out->supports("ioproxy")) write_error(path, std::string("the ") + out->format_name() + " writer cannot write to memory");
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput vec(bytes);
  if (!out->set_ioproxy(&vec) || !out->open(path, spec)) write_error(path, out->geterror());
  const auto xstride = static_cast<OIIO::stride_t>(type.size()) * spec.nchannels;
  const auto ystride = xstride * spec.width;
  const char* base = static_cast<const char*>(data);
  bool ok;
  if (bottom_up) ok = out->write_image(type, base + (spec.height - 1) * ystride, xstride, -ystride);
  else ok = out->write_image(type, base, xstride, ystride);
  if (!ok || !out->close()) write_error(path, out->geterror());
  out.reset();
  commit_bytes(path, bytes);
}

void check_args(const std::string& path, int width, int height, int channels, const void* data) {
  if (width < 1 || height < 1 || width > kMaxTextureSize * 4 || height > kMaxTextureSize * 4)
    write_error(path, "bad size " + std::to_string(width) + "x" + std::to_string(height));
  if (channels < 1 || channels > 4) write_error(path, std::to_string(channels) + " channels (PNG takes 1 to 4)");
  if (data == nullptr) write_error(path, "no pixel data");
}

/// OpenImageIO 2.4's PNG reader leaves libpng's default error handler in place, which prints
/// "libpng error: …" on stderr before the error reaches us: two lines for one error. While a file
/// is decoded, stderr (fd 2) points at /dev/null; the message is in OpenImageIO's error text, which
/// read_error() reports. Reads are serialized by this (they are short and never nested).
/// In fuzz builds (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION) stderr stays open: libFuzzer's and
/// the sanitizers' reports of a fault inside the decoder would otherwise go to /dev/null.
class QuietStderr {
 public:
  QuietStderr() : lock_(mutex()) {
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
    return;
#endif
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int saved_ = -1;
};

/// Opens `path` and checks its header (size, channels, limits) before anything is allocated.
std::unique_ptr<OIIO::ImageInput> open_checked(const std::string& path, const ReadLimits& limits) {
  // Only the reader the extension names parses a file: OpenImageIO would otherwise hand a file
  // its reader rejects to every other reader it has (dozens of parsers, and slow).
  static const bool one_reader = OIIO::attribute("try_all_readers", 0);
  (void)one_reader;
  // Keep alpha as stored (unassociated), do not let the reader premultiply colour by it.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) read_error(path, OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep) read_error(path, "deep images are not supported");
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.nchannels > 1024)
    read_error(path, "bad header: " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ", " +
                         std::to_string(spec.nchannels) + " channels");
  if (spec.depth > 1) read_error(path, "volume images (depth " + std::to_string(spec.depth) + ") are not supported");
  const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
  if (spec.width > limits.max_side || spec.height > limits.max_side)
    read_error(path, size + " pixels exceeds the limit of " + std::to_string(limits.max_side) + " per side");
  if (static_cast<int64_t>(spec.width) * spec.height > limits.max_pixels)
    read_error(path, size + " pixels exceeds the limit of " + std::to_string(limits.max_pixels) + " pixels");
  // Many channels multiply the pixels: at most the values of max_pixels RGBA pixels.
  // (no overflow: width * height <= max_pixels, which is at most 2^52, and channels <= 1024)
  if (static_cast<int64_t>(spec.width) * spec.height * spec.nchannels / 4 > limits.max_pixels)
    read_error(path, size + " pixels of " + std::to_string(spec.nchannels) + " channels exceeds the limit of " +
                         std::to_string(limits.max_pixels) + " RGBA pixels");
  return in;
}

}  // namespace

ImageInfo read_image_info(const std::string& path, const ReadLimits& limits) {
  const QuietStderr quiet;
  auto in = open_checked(path, limits);
  ImageInfo info{in->spec().width, in->spec().height, in->spec().nchannels};
  in->close();
  return info;
}

ImageData read_image(const std::string& path, const ReadLimits& limits) {
  const QuietStderr quiet;
  auto in = open_checked(path, limits);
  const OIIO::ImageSpec& spec = in->spec();
  const int64_t pixels = static_cast<int64_t>(spec.width) * spec.height;
  ImageData img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  img.channel_names.assign(spec.channelnames.begin(), spec.channelnames.end());
  img.channel_names.resize(static_cast<size_t>(img.channels));
  img.pixels.resize(static_cast<size_t>(pixels) * static_cast<size_t>(img.channels));
  // 8- and 16-bit files are read as integers and decoded here by the UNORM rule (code / 255.0f or
  // code / 65535.0f, correctly rounded), so a file's bytes give exactly the values a texture of
  // those bytes gives. Everything else is converted to float by OpenImageIO.
  const size_t count = img.pixels.size();
  if (spec.format == OIIO::TypeDesc::UINT8 || spec.format == OIIO::TypeDesc::UINT16) {
    const bool eight = spec.format == OIIO::TypeDesc::UINT8;
    std::vector<uint8_t> raw(count * (eight ? 1 : 2));
    if (!in->read_image(0, 0, 0, img.channels, spec.format, raw.data())) read_error(path, in->geterror());
    if (eight) {
      for (size_t i = 0; i < count; ++i) img.pixels[i] = static_cast<float>(raw[i]) / 255.0f;
    } else {
      const auto* r16 = reinterpret_cast<const uint16_t*>(raw.data());
      for (size_t i = 0; i < count; ++i) img.pixels[i] = static_cast<float>(r16[i]) / 65535.0f;
    }
  } else if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
    read_error(path, in->geterror());
  }
  if (in->has_error()) read_error(path, in->geterror());
  in->close();
  return img;
}

void write_png8(const std::string& path, int width, int height, int channels, const uint8_t* data, bool bottom_up) {
  check_args(path, width, height, channels, data);
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // the data is not premultiplied: write it as is
  write_atomic(path, spec, OIIO::TypeDesc::UINT8, data, bottom_up);
}

void write_png16(const std::string& path, int width, int height, int channels, const uint16_t* data,
                 bool bottom_up) {
  check_args(path, width, height, channels, data);
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT16);
  spec.attribute("oiio:UnassociatedAlpha", 1);
  write_atomic(path, spec, OIIO::TypeDesc::UINT16, data, bottom_up);
}

void write_exr(const std::string& path, int width, int height, const std::vector<ExrLayer>& layers, bool bottom_up,
               ExrPixel pixel) {
  if (width < 1 || height < 1 || width > kMaxTextureSize * 4 || height > kMaxTextureSize * 4)
    write_error(path, "bad size " + std::to_string(width) + "x" + std::to_string(height));
  std::vector<std::string> names;
  for (const auto& l : layers) {
    if (l.channels.empty()) write_error(path, "layer '" + l.name + "' has no channels");
    if (l.data == nullptr) write_error(path, "layer '" + l.name + "' has no data");
    for (const auto& c : l.channels) names.push_back(l.name.empty() ? c : l.name + "." + c);
  }
  if (names.empty()) write_error(path, "no layers");
  for (size_t i = 0; i < names.size(); ++i)
    for (size_t j = i + 1; j < names.size(); ++j)
      if (names[i] == names[j]) write_error(path, "channel '" + names[i] + "' given twice");
  const int nc = static_cast<int>(names.size());
  const size_t npix = static_cast<size_t>(width) * static_cast<size_t>(height);
  std::vector<float> buf(npix * static_cast<size_t>(nc));
  int c0 = 0;
  for (const auto& l : layers) {
    const int lc = static_cast<int>(l.channels.size());
    for (size_t p = 0; p < npix; ++p)
      for (int c = 0; c < lc; ++c) buf[p * nc + c0 + c] = l.data[p * lc + c];
    c0 += lc;
  }
  OIIO::ImageSpec spec(width, height, nc, pixel == ExrPixel::Half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  spec.alpha_channel = -1;
  for (int c = 0; c < nc; ++c)
    if (names[c] == "A") spec.alpha_channel = c;
  spec.attribute("compression", "zip");
  write_atomic(path, spec, OIIO::TypeDesc::FLOAT, buf.data(), bottom_up);
}

#else  // !CGPIPE_HAVE_OIIO

}  // namespace

namespace {
constexpr const char* kNoImageIo = "cgpipe was built without OpenImageIO (CGPIPE_IMAGE_IO=OFF)";
}  // namespace

ImageInfo read_image_info(const std::string& path, const ReadLimits&) { read_error(path, kNoImageIo); }
ImageData read_image(const std::string& path, const ReadLimits&) { read_error(path, kNoImageIo); }
void write_png8(const std::string& path, int, int, int, const uint8_t*, bool) { write_error(path, kNoImageIo); }
void write_png16(const std::string& path, int, int, int, const uint16_t*, bool) { write_error(path, kNoImageIo); }
void write_exr(const std::string& path, int, int, const std::vector<ExrLayer>&, bool, ExrPixel) {
  write_error(path, kNoImageIo);
}

#endif  // CGPIPE_HAVE_OIIO

void register_temporary(const std::string& path) {
  if (path.size() >= kTempPathMax) return;
  for (int i = 0; i < kTempSlots; ++i) {
    int expected = 0;
    if (g_temp_state[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(g_temp_path[i], path.c_str(), path.size() + 1);
      g_temp_state[i].store(2);
      return;
    }
  }
}

void unregister_temporary(const std::string& path) {
  for (int i = 0; i < kTempSlots; ++i) {
    int expected = 2;
    if (g_temp_state[i].load() == 2 && path == g_temp_path[i] && g_temp_state[i].compare_exchange_strong(expected, 1)) {
      g_temp_state[i].store(0);
      return;
    }
  }
}

void remove_registered_temporaries() noexcept {
  for (int i = 0; i < kTempSlots; ++i)
    if (g_temp_state[i].load() == 2) ::unlink(g_temp_path[i]);
}

}  // namespace tex
