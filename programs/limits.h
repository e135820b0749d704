// Limits checked before a render allocates: an estimate of the memory a run needs, refused with
// one line (exit code 3) above a limit (`--max-memory`, default: 8 GiB or 3/4 of the physical
// memory, whichever is less). Sizes themselves (framebuffer and texture sides, cube size, mesh
// counts, frame numbers) are checked by validate(), the image reader (from the header) and the
// OBJ reader; this adds their sum. programs/CLI.md ("Limits") lists every limit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "programs/scene.h"

namespace cgprog {

/// Bytes a run needs, by what needs them (each item an upper estimate of its peak).
struct MemoryEstimate {
  struct Item {
    std::string what;  ///< "colour buffer", "depth buffer", "dump 'lightDir'", "normalMap texture" …
    uint64_t bytes = 0;
  };
  std::vector<Item> items;
  uint64_t total() const;
  /// "2.0 GiB: colour buffer 1.0 GiB, depth buffer 1.0 GiB, …" (the largest items first, up to 4).
  std::string summary() const;
};

/// What the render of `s` with `opts` needs: framebuffer planes (RGBA8, RGBA32F with float_color,
/// depth), the --dump buffers, the encoded output (`writes_image`, `dump_file`), the textures with
/// their mip chains (image sizes from the file headers: no pixel is read), the cube map, the mesh
/// (an OBJ file from its size) and the pipeline's per-vertex outputs. Throws tex::Error for an
/// unreadable image header.
MemoryEstimate estimate_memory(const Scene& s, const RenderOptions& opts, bool writes_image, bool dump_file);
/// The part of it a Renderer holds between frames: its textures (as built), the normalization cube
/// and the mesh; a frame's buffers exist only while it is drawn.
MemoryEstimate renderer_memory(const Scene& s);

/// min(8 GiB, 3/4 of the physical memory).
uint64_t default_memory_limit();
/// "8G", "512M", "1.5GiB", "100000" (bytes), "0" (no limit); K, M, G, T are powers of 1024.
/// False for anything else.
bool parse_byte_size(const std::string& text, uint64_t& bytes);
/// 1536 -> "1.5 KiB", 3 << 30 -> "3.0 GiB".
std::string format_bytes(uint64_t bytes);

/// Throws SceneError "needs about X (…), more than the memory limit of Y (--max-memory)" when
/// limit > 0 and the estimate exceeds it.
void check_memory(const MemoryEstimate& estimate, uint64_t limit);

}  // namespace cgprog
