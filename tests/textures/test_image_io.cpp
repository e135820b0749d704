// Image I/O: PNG 8/16 and EXR round trips, named EXR channels, refusal of bad, truncated and
// oversized files, and writes that never leave a half-written or temporary file behind.
#include <gtest/gtest.h>
#include <grp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>

#include <filesystem>
#include <fstream>
#include <random>

#include "textures/image_io.h"

namespace fs = std::filesystem;

// OpenImageIO 2.4's PNG reader leaks its error string when libpng longjmps out of a read of a
// truncated file (PNGInput::PngReadCallback); not ours. LeakSanitizer reads these hooks; the full
// (slow) unwinder is needed for the suppression to see OpenImageIO's frame.
extern "C" const char* __asan_default_options();
extern "C" const char* __asan_default_options() { return "fast_unwind_on_malloc=0"; }
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
  return "leak:OpenImageIO_v2_4::PNGInput::PngReadCallback\n";
}

namespace {

class ImageIO : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cgpipe_image_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  int temp_files() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) n += e.path().filename().string().ends_with(".tmp");
    return n;
  }
  fs::path dir_;
};

std::string read_all(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void write_all(const std::string& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

TEST_F(ImageIO, Png8RoundTripAndRowOrder) {
  const uint8_t px[] = {0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 255};
  tex::write_png8(path("a.png"), 3, 2, 3, px, false);
  const auto img = tex::read_image(path("a.png"));
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  ASSERT_EQ(img.channels, 3);
  for (int i = 0; i < 18; ++i) EXPECT_EQ(img.pixels[i], px[i] / 255.0f);
  EXPECT_EQ(img.channel_names, (std::vector<std::string>{"R", "G", "B"}));
  // bottom_up: memory row 0 is the bottom row of the file.
  tex::write_png8(path("b.png"), 3, 2, 3, px, true);
  const auto flip = tex::read_image(path("b.png"));
  EXPECT_EQ(flip.at(0, 0, 0), px[9] / 255.0f);
  EXPECT_EQ(flip.at(2, 1, 2), px[8] / 255.0f);
  EXPECT_EQ(temp_files(), 0);
}

TEST_F(ImageIO, Png16RoundTrip) {
  const uint16_t px[] = {0, 1, 65535, 40000, 12345, 54321, 7, 65534};
  tex::write_png16(path("a.png"), 2, 2, 2, px, false);
  const auto img = tex::read_image(path("a.png"));
  ASSERT_EQ(img.channels, 2);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(img.pixels[i], px[i] / 65535.0f) << i;
}

TEST_F(ImageIO, ExrLayersAndChannelNames) {
  const int w = 3, h = 2;
  std::vector<float> rgb(w * h * 3), depth(w * h), dir(w * h * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = 0.1f * i - 0.3f;
  for (size_t i = 0; i < depth.size(); ++i) depth[i] = 1000.0f + 0.123f * i;
  for (size_t i = 0; i < dir.size(); ++i) dir[i] = -1.0f + 0.07f * i;
  const std::vector<tex::ExrLayer> layers = {
      {"", {"R", "G", "B"}, rgb.data()}, {"depth", {"Z"}, depth.data()}, {"lightDirection", {"x", "y", "z"}, dir.data()}};
  for (auto pixel : {tex::ExrPixel::Float, tex::ExrPixel::Half}) {
    tex::write_exr(path("a.exr"), w, h, layers, false, pixel);
    const auto img = tex::read_image(path("a.exr"));
    ASSERT_EQ(img.channels, 7);
    auto find = [&](const std::string& n) {
      for (int c = 0; c < img.channels; ++c)
        if (img.channel_names[c] == n) return c;
      ADD_FAILURE() << "no channel " << n;
      return 0;
    };
    const float tol = pixel == tex::ExrPixel::Float ? 0.0f : 1e-3f;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t p = static_cast<size_t>(y) * w + x;
        EXPECT_NEAR(img.at(x, y, find("R")), rgb[p * 3], tol);
        EXPECT_NEAR(img.at(x, y, find("B")), rgb[p * 3 + 2], tol);
        EXPECT_NEAR(img.at(x, y, find("depth.Z")), depth[p], pixel == tex::ExrPixel::Float ? 0.0f : 0.5f);
        EXPECT_NEAR(img.at(x, y, find("lightDirection.x")), dir[p * 3], tol);
        EXPECT_NEAR(img.at(x, y, find("lightDirection.z")), dir[p * 3 + 2], tol);
      }
  }
  EXPECT_THROW(tex::write_exr(path("b.exr"), w, h, {{"", {"R", "R"}, rgb.data()}}, false), tex::Error);
  EXPECT_EQ(temp_files(), 0);
}

TEST_F(ImageIO, BadFilesNameTheFile) {
  write_all(path("text.png"), "this is not a PNG file\n");
  std::vector<uint8_t> noise(64 * 64 * 3);
  for (size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<uint8_t>(i * 2654435761u >> 13);
  tex::write_png8(path("full.png"), 64, 64, 3, noise.data(), false);
  const std::string bytes = read_all(path("full.png"));
  write_all(path("cut.png"), bytes.substr(0, bytes.size() / 2));
  for (const char* name : {"text.png", "cut.png", "missing.png"}) {
    try {
      (void)tex::read_image(path(name));
      ADD_FAILURE() << name << " was read";
    } catch (const tex::Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("cannot read image '" + path(name) + "': ", 0), 0u) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

TEST_F(ImageIO, GiantHeaderRefusedBeforeAllocating) {
  const uint8_t px[] = {1, 2, 3};
  tex::write_png8(path("tiny.png"), 1, 1, 3, px, false);
  std::string b = read_all(path("tiny.png"));
  // IHDR: 8-byte signature, length (4), "IHDR" (4), width (4), height (4) … CRC over type + data.
  ASSERT_EQ(b.substr(12, 4), "IHDR");
  auto put32 = [&](size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) b[at + k] = static_cast<char>(v >> (24 - 8 * k));
  };
  put32(16, 200000);
  put32(20, 200000);
  put32(29, crc32(reinterpret_cast<const unsigned char*>(b.data()) + 12, 17));
  write_all(path("giant.png"), b);
  try {
    (void)tex::read_image(path("giant.png"));
    ADD_FAILURE() << "giant header accepted";
  } catch (const tex::Error& e) {
    EXPECT_NE(std::string(e.what()).find(path("giant.png")), std::string::npos) << e.what();
  }
  // A limit below the image's size refuses an ordinary file too.
  std::vector<uint8_t> px20(20 * 20);
  tex::write_png8(path("20.png"), 20, 20, 1, px20.data(), false);
  EXPECT_THROW(tex::read_image(path("20.png"), {.max_pixels = 399}), tex::Error);
  EXPECT_EQ(tex::read_image(path("20.png"), {.max_pixels = 400}).width, 20);
}

TEST_F(ImageIO, FailedWriteLeavesNothingBehind) {
  // The destination is a directory: the rename fails after the temporary file was written.
  fs::create_directories(path("out.png"));
  write_all(path("out.png") + "/keep.txt", "x");
  const uint8_t px[] = {1, 2, 3, 4};
  EXPECT_THROW(tex::write_png8(path("out.png"), 2, 2, 1, px, false), tex::Error);
  EXPECT_TRUE(fs::is_directory(path("out.png")));
  EXPECT_EQ(read_all(path("out.png") + "/keep.txt"), "x");
  EXPECT_EQ(temp_files(), 0);
  // A folder that does not exist.
  EXPECT_THROW(tex::write_png8(path("nowhere/a.png"), 2, 2, 1, px, false), tex::Error);
  // An unknown extension.
  EXPECT_THROW(tex::write_png8(path("a.unknownext"), 2, 2, 1, px, false), tex::Error);
  EXPECT_EQ(temp_files(), 0);
}

TEST_F(ImageIO, UnwritableFolderKeepsTheExistingFile) {
  // Root ignores folder permissions, so the write attempt runs in a child process that first drops
  // to the unprivileged user 'nobody' (65534) when running as root (CI does); the folder (owned by
  // us, root or not) is made 0555. The child's exit code tells what happened.
  enum : int { kThrew = 0, kNoThrow = 1, kOtherError = 2, kCannotDrop = 3, kStillPrivileged = 4 };
  const uint8_t old_px[] = {9, 9, 9, 9};
  tex::write_png8(path("keep.png"), 2, 2, 1, old_px, false);
  const std::string before = read_all(path("keep.png"));
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                            fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  std::fflush(nullptr);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0) << "fork failed";
  if (child == 0) {
    ::alarm(30);  // never hang the test run
    if (::geteuid() == 0) {
      constexpr uid_t kNobody = 65534;
      if (::setgroups(0, nullptr) != 0 || ::setgid(kNobody) != 0 || ::setuid(kNobody) != 0) ::_exit(kCannotDrop);
      if (::setuid(0) == 0) ::_exit(kStillPrivileged);  // the drop must be irreversible
    }
    int code = kNoThrow;
    try {
      const uint8_t px[] = {1, 2, 3, 4};
      tex::write_png8(path("keep.png"), 2, 2, 1, px, false);
    } catch (const tex::Error&) {
      code = kThrew;
    } catch (...) {
      code = kOtherError;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  fs::permissions(dir_, fs::perms::owner_all);
  ASSERT_TRUE(WIFEXITED(status)) << "child ended by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), kThrew) << "0 threw tex::Error, 1 wrote, 2 other exception, 3 cannot drop "
                                            "privileges, 4 privileges not dropped";
  EXPECT_TRUE(read_all(path("keep.png")) == before);
  EXPECT_EQ(temp_files(), 0);
}

TEST_F(ImageIO, WriteFailingMidwayKeepsTheExistingFile) {
  // A file size limit makes the write itself fail (EFBIG), after the temporary file was created;
  // unlike folder permissions this works as root too.
  const uint8_t old_px[] = {9, 9, 9, 9};
  tex::write_png8(path("keep.png"), 2, 2, 1, old_px, false);
  const std::string before = read_all(path("keep.png"));
  std::vector<uint8_t> noise(256 * 256 * 3);
  std::mt19937 rng(1);
  for (auto& b : noise) b = static_cast<uint8_t>(rng() >> 24);  // incompressible: about 200 kB
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    tex::write_png8(path("keep.png"), 256, 256, 3, noise.data(), false);
  } catch (const tex::Error& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find(path("keep.png")), std::string::npos);
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_TRUE(read_all(path("keep.png")) == before);
  EXPECT_EQ(temp_files(), 0);
}

TEST_F(ImageIO, OverwriteReplacesAtomically) {
  const uint8_t a[] = {1, 2, 3, 4}, b[] = {200, 201, 202, 203};
  tex::write_png8(path("x.png"), 2, 2, 1, a, false);
  tex::write_png8(path("x.png"), 2, 2, 1, b, false);
  EXPECT_EQ(tex::read_image(path("x.png")).pixels[0], 200 / 255.0f);
  EXPECT_EQ(temp_files(), 0);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

}  // namespace
