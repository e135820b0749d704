// Writing what a render produced: the framebuffer as PNG or EXR, --dump buffers as one layered
// EXR, and the index page of `cgpipe render-all`. Channel and layer naming is documented in
// programs/CLI.md ("Dump files").
//
// Files are written through the tex:: writers (temporary file + rename). OutputSet adds
// all-or-nothing over several files of one frame: each is written under a temporary name beside
// its destination, and all are renamed into place only when every write succeeded, so a failed
// run leaves existing outputs untouched and no partial files.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/pipeline.h"

namespace cgprog {

/// An output file or folder cannot be written (exit code 4). One line, naming the file.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class ImageKind { Png, Exr };
/// From the extension (case-insensitive): .png or .exr; false for anything else.
bool image_kind(const std::filesystem::path& path, ImageKind& kind);

/// The colour buffer: PNG as 8-bit RGB (or RGBA with `alpha`), EXR as float channels R, G, B, A
/// (the unclamped RGBA32F buffer when the framebuffer has one, else the 8-bit values / 255).
/// Rows are flipped so the file's top row is the top of the image. Throws IoError.
void write_framebuffer(const std::string& path, const cgp::Framebuffer& fb, bool alpha);

/// EXR layer and channel names of a dump buffer: "depth" -> {"Z"}; "color" -> {"R","G","B","A"};
/// otherwise x, y, z, w for 1-4 components (5 or more: "0", "1", …).
std::vector<std::string> dump_channel_names(const std::string& name, int components);

/// The requested dump buffers as layers of one float EXR. "depth" comes from dumps.buffers when the
/// renderer filled it, else from the framebuffer's depth buffer; "color" from the colour buffer.
/// Throws IoError; throws std::invalid_argument when a requested name has no buffer (the caller
/// checks names first with missing_dumps()).
void write_dumps(const std::string& path, const cgp::Framebuffer& fb, const cgp::DumpBuffers& dumps,
                 const std::vector<std::string>& requested);
/// The requested names write_dumps() would find no buffer for.
std::vector<std::string> missing_dumps(const cgp::Framebuffer& fb, const cgp::DumpBuffers& dumps,
                                       const std::vector<std::string>& requested);

/// "out.png" -> "out.dump.exr".
std::string dump_path_for(const std::string& output);
/// "out.png", 7 -> "out_0007.png" (at least 4 digits).
std::string frame_path(const std::string& output, int frame);

/// Throws IoError unless the folder that will hold `file` exists, is a folder and is writable.
void check_writable_folder_of(const std::string& file);

/// All-or-nothing writing of one frame's files (see the top of this header).
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  ///< removes the temporaries unless committed
  /// A temporary path beside `final_path` (same extension) to write that file to.
  std::string stage(const std::string& final_path);
  /// Rename every staged file into place. Throws IoError.
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> files_;  ///< (temporary, final)
  bool committed_ = false;
};

/// One scene on the index page.
struct IndexEntry {
  std::string name, description, vertex_program, fragment_program;
  std::string image;  ///< file name relative to the index page's folder; empty if it failed
  int width = 0, height = 0;
  double milliseconds = 0;
  std::string error;  ///< the one-line error when the scene failed
};
/// dir/index.html: a self-contained page (inline CSS, no scripts) with the scenes side by side,
/// their names, programs, sizes, render times and a link to each image. Throws IoError.
void write_index_html(const std::filesystem::path& dir, const std::vector<IndexEntry>& entries);
/// The page's text (for tests).
std::string index_html(const std::vector<IndexEntry>& entries);
/// Text for HTML element content and attribute values: & < > " ' escaped.
std::string html_escape(const std::string& s);

}  // namespace cgprog
