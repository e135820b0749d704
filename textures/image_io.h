// Image reading and writing. OpenImageIO is used only behind this header (textures/image_io.cpp).
//
// Every writer writes to a temporary file in the destination folder and renames it into place, so
// a failed or interrupted write leaves any existing file untouched and no temporary file behind.
// Every failure throws tex::Error with a one-line message naming the file.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "texture.h"

namespace tex {

/// Pixels as float, interleaved, row 0 = the TOP row of the file (file order).
struct ImageData {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;
  std::vector<std::string> channel_names;  ///< as the file names them ("R", "G", "depth.Z" …)
  float at(int x, int y, int c) const { return pixels[(static_cast<size_t>(y) * width + x) * channels + c]; }
};

/// Checked against the file's header before any pixel is allocated or decoded.
struct ReadLimits {
  int64_t max_pixels = int64_t(16384) * 16384;  ///< width * height (at most 2^52); channels * width * height <= 4 * max_pixels
  int max_side = std::numeric_limits<int>::max();  ///< width and height (textures: kMaxTextureSize)
};
/// The limits of an image that becomes a texture: kMaxTextureSize per side.
inline constexpr ReadLimits kTextureReadLimits{int64_t(kMaxTextureSize) * kMaxTextureSize, kMaxTextureSize};
/// Any format OpenImageIO reads (PNG, JPEG, TIFF, EXR, HDR …), converted to float. The reader is
/// the one the file's extension names (a PNG named x.exr is an error: only that parser sees a file).
ImageData read_image(const std::string& path, const ReadLimits& limits = {});

/// What the header says, without reading pixels (for memory estimates); checks `limits` as read_image
/// does (by default only sizes no memory holds). Throws Error as read_image.
struct ImageInfo {
  int width = 0, height = 0, channels = 0;
};
ImageInfo read_image_info(const std::string& path, const ReadLimits& limits = {int64_t(1) << 40});

/// 8-bit or 16-bit PNG from interleaved unsigned data; `bottom_up` flips rows (GL framebuffers).
void write_png8(const std::string& path, int width, int height, int channels, const uint8_t* data, bool bottom_up);
void write_png16(const std::string& path, int width, int height, int channels, const uint16_t* data, bool bottom_up);

/// One named layer of an EXR file: channels named "<layer>.<channel>" (or "<channel>" when the
/// layer name is empty), data interleaved per pixel.
struct ExrLayer {
  std::string name;                   ///< e.g. "", "depth", "lightDirection"
  std::vector<std::string> channels;  ///< e.g. {"R","G","B","A"}, {"Z"}, {"x","y","z"}
  const float* data = nullptr;        ///< width * height * channels.size() floats
};
enum class ExrPixel : uint8_t { Half, Float };
void write_exr(const std::string& path, int width, int height, const std::vector<ExrLayer>& layers,
               bool bottom_up, ExrPixel pixel = ExrPixel::Float);

/// Temporary files being written, for a hard interrupt: the writers above and programs/output.h's
/// OutputSet register each temporary while it exists; remove_registered_temporaries() unlinks every
/// one of them and is async-signal-safe (for a SIGINT handler that then ends the program).
/// At most 64 at a time are tracked (a program writes a handful); paths longer than 4095 bytes are
/// not tracked.
void register_temporary(const std::string& path);
void unregister_temporary(const std::string& path);
void remove_registered_temporaries() noexcept;

}  // namespace tex
