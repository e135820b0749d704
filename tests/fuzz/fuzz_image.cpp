// Image loading through textures/image_io: the first byte picks the file extension (so every
// OpenImageIO reader cgpipe relies on is reached), the rest is the file. Bad files must end in a
// tex::Error naming the file; giant headers must be refused before allocating.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "textures/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {"png", "exr", "jpg", "tif", "hdr", "ppm", "bmp", "tga"};
  const std::string path = "/tmp/cgpipe-fuzz-" + std::to_string(::getpid()) + "." + kExt[data[0] % 8];
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  // The limits cgpipe reads every image with (kTextureReadLimits: 16384 per side), with fewer pixels
  // so that each input decodes quickly. Without the side limit a 5888882 x 2 PGM header made
  // OpenImageIO ask for over 2 GiB (kept in the corpus).
  tex::ReadLimits limits = tex::kTextureReadLimits;
  limits.max_pixels = 4096 * 4096;
  try {
    tex::ImageData img = tex::read_image(path, limits);
    if (static_cast<int64_t>(img.width) * img.height > limits.max_pixels) __builtin_trap();
  } catch (const tex::Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
