// Framebuffer, dump and index-page writing (see output.h).
#include "programs/output.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "textures/image_io.h"
#include "textures/texture.h"

namespace cgprog {

namespace fs = std::filesystem;

bool image_kind(const fs::path& path, ImageKind& kind) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") {
    kind = ImageKind::Png;
    return true;
  }
  if (ext == ".exr") {
    kind = ImageKind::Exr;
    return true;
  }
  return false;
}

namespace {

/// The tex:: writers throw tex::Error naming the file; a failure to write is an I/O error here.
template <class F>
void io(const std::string& final_path, F&& write) {
  try {
    write();
  } catch (const tex::Error& e) {
    throw IoError(std::string("cannot write '") + final_path + "': " + e.what());
  }
}

/// The colour buffer as float RGBA (rows bottom-up).
std::vector<float> color_floats(const cgp::Framebuffer& fb) {
  if (fb.rgba32f()) return fb.rgba32f_image();
  const std::vector<uint8_t> c = fb.rgba8_image();
  std::vector<float> out(c.size());
  for (size_t i = 0; i < c.size(); ++i) out[i] = static_cast<float>(c[i]) / 255.0f;
  return out;
}

const cgp::DumpBuffers::Buffer* find_buffer(const cgp::DumpBuffers& dumps, const std::string& name) {
  for (const auto& b : dumps.buffers) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

}  // namespace

void write_framebuffer(const std::string& path, const cgp::Framebuffer& fb, bool alpha) {
  ImageKind kind{};
  if (!image_kind(path, kind)) throw IoError("cannot write '" + path + "': the name must end in .png or .exr");
  const int w = fb.width(), h = fb.height();
  if (kind == ImageKind::Png) {
    const std::vector<uint8_t> rgba = fb.rgba8_image();
    if (alpha) {
      io(path, [&] { tex::write_png8(path, w, h, 4, rgba.data(), /*bottom_up=*/true); });
      return;
    }
    std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
    const uint8_t* c = rgba.data();
    for (size_t i = 0, n = static_cast<size_t>(w) * h; i < n; ++i) {
      rgb[3 * i] = c[4 * i];
      rgb[3 * i + 1] = c[4 * i + 1];
      rgb[3 * i + 2] = c[4 * i + 2];
    }
    io(path, [&] { tex::write_png8(path, w, h, 3, rgb.data(), /*bottom_up=*/true); });
    return;
  }
  std::vector<float> rgba = color_floats(fb);
  io(path, [&] {
    tex::write_exr(path, w, h, {tex::ExrLayer{"", {"R", "G", "B", "A"}, rgba.data()}}, /*bottom_up=*/true,
                   tex::ExrPixel::Float);
  });
}

std::vector<std::string> dump_channel_names(const std::string& name, int components) {
  if (name == "depth" && components == 1) return {"Z"};
  if (name == "color" && components == 4) return {"R", "G", "B", "A"};
  static const char* xyzw[] = {"x", "y", "z", "w"};
  std::vector<std::string> out;
  for (int c = 0; c < components; ++c) out.push_back(components <= 4 ? xyzw[c] : std::to_string(c));
  return out;
}

std::vector<std::string> missing_dumps(const cgp::Framebuffer& fb, const cgp::DumpBuffers& dumps,
                                       const std::vector<std::string>& requested) {
  std::vector<std::string> missing;
  for (const auto& name : requested) {
    if (find_buffer(dumps, name)) continue;
    if (name == "color") continue;
    if (name == "depth" && fb.depth()) continue;
    missing.push_back(name);
  }
  return missing;
}

void write_dumps(const std::string& path, const cgp::Framebuffer& fb, const cgp::DumpBuffers& dumps,
                 const std::vector<std::string>& requested) {
  const int w = fb.width(), h = fb.height();
  const size_t pixels = static_cast<size_t>(w) * h;
  std::vector<std::vector<float>> own;  // buffers made here (colour, depth)
  own.reserve(requested.size());
  std::vector<tex::ExrLayer> layers;
  for (const auto& name : requested) {
    if (const auto* b = find_buffer(dumps, name)) {
      if (b->components < 1 || b->data.size() != pixels * static_cast<size_t>(b->components))
        throw std::invalid_argument("dump buffer '" + name + "' has the wrong size");
      layers.push_back({name, dump_channel_names(name, b->components), b->data.data()});
    } else if (name == "depth" && fb.depth()) {
      own.push_back(fb.depth_image());
      layers.push_back({name, {"Z"}, own.back().data()});
    } else if (name == "color") {
      own.push_back(color_floats(fb));
      layers.push_back({name, {"R", "G", "B", "A"}, own.back().data()});
    } else {
      throw std::invalid_argument("no dump buffer named '" + name + "'");
    }
  }
  io(path, [&] { tex::write_exr(path, w, h, layers, /*bottom_up=*/true, tex::ExrPixel::Float); });
}

std::string dump_path_for(const std::string& output) {
  fs::path p(output);
  return (p.parent_path() / (p.stem().string() + ".dump.exr")).string();
}

std::string frame_path(const std::string& output, int frame) {
  fs::path p(output);
  char num[32];
  std::snprintf(num, sizeof num, "_%04d", frame);
  return (p.parent_path() / (p.stem().string() + num + p.extension().string())).string();
}

void check_writable_folder_of(const std::string& file) {
  fs::path dir = fs::path(file).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw IoError("cannot write '" + file + "': folder '" + dir.string() + "' does not exist");
  if (!fs::is_directory(dir, ec)) throw IoError("cannot write '" + file + "': '" + dir.string() + "' is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw IoError("cannot write '" + file + "': folder '" + dir.string() + "' is not writable");
  if (fs::is_directory(file, ec)) throw IoError("cannot write '" + file + "': it is a folder");
}

OutputSet::~OutputSet() {
  for (const auto& f : files_) {
    std::error_code ec;
    if (!committed_) fs::remove(f.first, ec);
    tex::unregister_temporary(f.first);
  }
}

std::string OutputSet::stage(const std::string& final_path) {
  static std::atomic<int> counter{0};
  fs::path p(final_path);
  std::string tmp_name = std::string(".") + p.stem().string() + ".cgpipe-tmp-" + std::to_string(::getpid()) + "-" +
                         std::to_string(counter++) + p.extension().string();
  std::string tmp = (p.parent_path() / tmp_name).string();
  files_.emplace_back(tmp, final_path);
  tex::register_temporary(tmp);  // a hard interrupt (second Ctrl-C) removes it
  return tmp;
}

void OutputSet::commit() {
  for (const auto& [tmp, final_path] : files_) {
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    if (ec) throw IoError("cannot write '" + final_path + "': " + ec.message());
  }
  committed_ = true;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string index_html(const std::vector<IndexEntry>& entries) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<title>cgpipe: built-in scenes</title>\n<style>\n"
       "body{font-family:system-ui,sans-serif;background:#1d1f21;color:#ddd;margin:2em}\n"
       "h1{font-weight:normal}\n"
       ".grid{display:flex;flex-wrap:wrap;gap:1.5em}\n"
       "figure{margin:0;background:#282a2e;padding:.8em;border-radius:6px;max-width:420px}\n"
       "figure img{display:block;max-width:400px;height:auto;image-rendering:pixelated}\n"
       "figcaption{margin-top:.5em;font-size:.9em;line-height:1.4}\n"
       ".name{font-size:1.15em;font-weight:bold;color:#fff}\n"
       "code{color:#b5bd68}\n.err{color:#cc6666}\na{color:#81a2be}\n"
       "</style>\n</head>\n<body>\n<h1>cgpipe: built-in scenes</h1>\n<div class=\"grid\">\n";
  for (const auto& e : entries) {
    o << "<figure>\n";
    if (!e.image.empty()) {
      o << "<a href=\"" << html_escape(e.image) << "\"><img src=\"" << html_escape(e.image) << "\" width=\""
        << e.width << "\" height=\"" << e.height << "\" alt=\"" << html_escape(e.name) << "\"></a>\n";
    }
    o << "<figcaption>\n<div class=\"name\">" << html_escape(e.name) << "</div>\n";
    if (!e.description.empty()) o << "<div>" << html_escape(e.description) << "</div>\n";
    o << "<div><code>" << html_escape(e.vertex_program) << "</code> + <code>" << html_escape(e.fragment_program)
      << "</code></div>\n";
    o << "<div>" << e.width << "&times;" << e.height;
    if (e.error.empty()) {
      char ms[32];
      std::snprintf(ms, sizeof ms, "%.1f", e.milliseconds);
      o << ", " << ms << " ms";
    }
    o << "</div>\n";
    if (!e.image.empty()) o << "<div><a href=\"" << html_escape(e.image) << "\">" << html_escape(e.image) << "</a></div>\n";
    if (!e.error.empty()) o << "<div class=\"err\">failed: " << html_escape(e.error) << "</div>\n";
    o << "</figcaption>\n</figure>\n";
  }
  o << "</div>\n</body>\n</html>\n";
  return o.str();
}

void write_index_html(const fs::path& dir, const std::vector<IndexEntry>& entries) {
  const fs::path final_path = dir / "index.html";
  OutputSet set;
  const std::string tmp = set.stage(final_path.string());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write '" + final_path.string() + "': cannot create the file");
    out << index_html(entries);
    out.flush();
    if (!out) throw IoError("cannot write '" + final_path.string() + "': write failed");
  }
  set.commit();
}

}  // namespace cgprog
