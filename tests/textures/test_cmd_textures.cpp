// The texture subcommands of the cgpipe CLI (programs/cmd_textures.cpp), run in-process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "programs/cmd_textures.h"
#include "textures/image_io.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = 0;
  std::string out, err;
};

Result run_cli(std::vector<std::string> args, const std::string& input = "") {
  CLI::App app("cgpipe");
  app.require_subcommand(1);
  cgprog::add_texture_commands(app);
  args.insert(args.begin(), "cgpipe");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  std::istringstream in(input);
  std::ostringstream out;
  auto* old_in = std::cin.rdbuf(in.rdbuf());
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  Result r;
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::RuntimeError& e) {
    r.code = e.get_exit_code();
    r.err = e.what();
  } catch (const CLI::ParseError& e) {
    r.code = 2;
    r.err = e.what();
  }
  std::cin.rdbuf(old_in);
  std::cout.rdbuf(old_out);
  r.out = out.str();
  return r;
}

std::vector<std::vector<double>> csv_rows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream ss(text);
  std::string line;
  std::getline(ss, line);  // header
  while (std::getline(ss, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    std::string item;
    while (std::getline(ls, item, ',')) v.push_back(std::stod(item));
    rows.push_back(v);
  }
  return rows;
}

class Cmd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cgpipe_cmd_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& n) const { return (dir_ / n).string(); }
  fs::path dir_;
};

TEST_F(Cmd, SampleCubeArgumentsAndStdin) {
  auto r = run_cli({"sample", "--cube", "32", "3,1.5,0.9"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, 14), "x,y,z,r,g,b,a\n");
  auto rows = csv_rows(r.out);
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].size(), 7u);
  EXPECT_NEAR(rows[0][3], 0.9296, 1e-4);  // spec §6.1
  EXPECT_NEAR(rows[0][4], 0.7151, 1e-4);
  EXPECT_NEAR(rows[0][5], 0.6286, 1e-4);
  r = run_cli({"sample", "--cube", "32", "--normalize", "math"}, "x,y,z\n3,1.5,0.9\n\n0,0,-2\n");
  ASSERT_EQ(r.code, 0) << r.err;
  rows = csv_rows(r.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[0][3], 0.9319, 1e-4);
  EXPECT_EQ(rows[1][5], 0.0);
  EXPECT_EQ(rows[1][3], 0.5);
}

TEST_F(Cmd, SampleErrors) {
  auto r = run_cli({"sample", "--cube", "32"}, "1,2,3\n1,2\n");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  r = run_cli({"sample", "1,2"});
  EXPECT_EQ(r.code, 2);
  r = run_cli({"sample", "--cube", "32", "--filter", "bilinear", "1,0,0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bilinear"), std::string::npos);
  r = run_cli({"sample", "--image", path("missing.png"), "0.5,0.5"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(path("missing.png")), std::string::npos);
}

TEST_F(Cmd, SampleBrickAndImage) {
  auto r = run_cli({"sample", "--brick", "0.5,0.5", "0.25,0.75"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto rows = csv_rows(r.out);
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_GT(row[4], 0.85);  // blue: normals point out of the wall
    EXPECT_EQ(row[5], 1.0);
  }
  const uint8_t px[] = {10, 20, 30, 40};  // 2x2 gray, file row 0 = top = t = 1
  tex::write_png8(path("g.png"), 2, 2, 1, px, false);
  r = run_cli({"sample", "--image", path("g.png"), "--filter", "nearest", "0.25,0.25", "0.75,0.75"});
  ASSERT_EQ(r.code, 0) << r.err;
  rows = csv_rows(r.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FLOAT_EQ(rows[0][2], 30 / 255.0f);  // bottom-left
  EXPECT_FLOAT_EQ(rows[1][2], 20 / 255.0f);  // top-right
}

TEST_F(Cmd, CubemapCrossAndLayers) {
  auto r = run_cli({"cubemap", path("c.png"), "--size", "32"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto img = tex::read_image(path("c.png"));
  ASSERT_EQ(img.width, 128);
  ASSERT_EQ(img.height, 96);
  // +X is cell (2, 1); its texel (0, 0) (row 0 = top of the cell) is (202, 200, 200) (spec §6.2).
  EXPECT_FLOAT_EQ(img.at(64, 32, 0), 202 / 255.0f);
  EXPECT_FLOAT_EQ(img.at(64, 32, 1), 200 / 255.0f);
  // −Z is cell (3, 1); texel (0, 31) is (200, 55, 53).
  EXPECT_FLOAT_EQ(img.at(96, 63, 1), 55 / 255.0f);
  EXPECT_EQ(img.at(0, 0, 0), 0.0f);  // empty cell
  r = run_cli({"cubemap", path("c.exr"), "--size", "4", "--format", "rgb32f", "--encoding", "nearest", "--layout",
               "layers"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto e = tex::read_image(path("c.exr"));
  EXPECT_EQ(e.channels, 18);
  for (const char* n : {"px.R", "nx.G", "py.B", "ny.R", "pz.G", "nz.B"})
    EXPECT_NE(std::find(e.channel_names.begin(), e.channel_names.end(), n), e.channel_names.end()) << n;
  r = run_cli({"cubemap", path("c.png"), "--size", "8", "--format", "rgb16"});
  EXPECT_EQ(r.code, 2);  // toolkit encoding is rgb8 only
  r = run_cli({"cubemap", path("c.png"), "--size", "8", "--layout", "layers"});
  EXPECT_EQ(r.code, 2);
}

TEST_F(Cmd, NormalmapFromARampImage) {
  // 16x16 gray, value 16 x / 255 along x; --scale 2 gives slope k = 32/255 per texel.
  std::vector<uint8_t> px(16 * 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) px[y * 16 + x] = static_cast<uint8_t>(16 * x);
  tex::write_png8(path("h.png"), 16, 16, 1, px.data(), false);
  auto r = run_cli({"normalmap", path("h.png"), path("n.png"), "--scale", "2", "--wrap", "clamp"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto n = tex::read_image(path("n.png"));
  ASSERT_EQ(n.channels, 3);
  const double k = 32.0 / 255.0, len = std::sqrt(1 + k * k);
  EXPECT_NEAR(n.at(5, 7, 0), 0.5 - 0.5 * k / len, 1.0 / 255);
  EXPECT_NEAR(n.at(5, 7, 1), 0.5, 1.0 / 255);
  EXPECT_NEAR(n.at(5, 7, 2), 0.5 + 0.5 / len, 1.0 / 255);
  // Transposed: heights grow down the file, i.e. fall with t: n.y = +k with green up, −k down.
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) px[y * 16 + x] = static_cast<uint8_t>(16 * y);
  tex::write_png8(path("v.png"), 16, 16, 1, px.data(), false);
  ASSERT_EQ(run_cli({"normalmap", path("v.png"), path("up.png"), "--scale", "2", "--kernel", "sobel"}).code, 0);
  ASSERT_EQ(run_cli({"normalmap", path("v.png"), path("dn.exr"), "--scale", "2", "--kernel", "sobel", "--green",
                     "down", "--format", "rgb32f"})
                .code,
            0);
  EXPECT_NEAR(tex::read_image(path("up.png")).at(5, 7, 1), 0.5 + 0.5 * k / len, 1.0 / 255);
  EXPECT_NEAR(tex::read_image(path("dn.exr")).at(5, 7, 1), 0.5 - 0.5 * k / len, 1e-6);
  // Errors: missing input (3), output that cannot be written (4), bad option (2).
  r = run_cli({"normalmap", path("none.png"), path("x.png")});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(path("none.png")), std::string::npos);
  fs::create_directories(path("dir.png"));
  EXPECT_EQ(run_cli({"normalmap", path("h.png"), path("dir.png")}).code, 4);
  EXPECT_EQ(run_cli({"normalmap", path("h.png"), path("x.png"), "--kernel", "prewitt"}).code, 2);
  EXPECT_EQ(run_cli({"normalmap", path("h.png"), path("x.png"), "--format", "rgb32f"}).code, 2);
}

}  // namespace

// ---- the CSV reader of `cgpipe sample` (cgprog::read_sample_csv) ---------------------------------
namespace {

std::vector<cgprog::SampleCoord> csv(const std::string& text, int components, cgprog::SampleCsvLimits limits = {}) {
  std::istringstream in(text);
  return cgprog::read_sample_csv(in, components, limits);
}

/// The CommandError read_sample_csv throws for `text`, as "exit code|message".
std::string csv_error(const std::string& text, int components, cgprog::SampleCsvLimits limits = {}) {
  try {
    csv(text, components, limits);
  } catch (const cgprog::CommandError& e) {
    return std::to_string(e.exit_code) + "|" + e.what();
  }
  return "no error";
}

}  // namespace

TEST(SampleCsv, ReadsRowsSkippingHeaderAndBlankLines) {
  const auto rows = csv("x,y,z\n3, 1.5 ,0.9\r\n\n  \n-1e-3,+2,0x1p-2\n", 3);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (cgprog::SampleCoord{3.0f, 1.5f, 0.9f}));
  EXPECT_EQ(rows[1], (cgprog::SampleCoord{-1e-3f, 2.0f, 0.25f}));
  const auto st = csv("0.25,0.75", 2);  // no final newline
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0], (cgprog::SampleCoord{0.25f, 0.75f, 0.0f}));
  EXPECT_TRUE(csv("", 2).empty());
  EXPECT_TRUE(csv("s,t\n", 2).empty());
}

TEST(SampleCsv, BadLinesNameTheLineAndWhatWasExpected) {
  EXPECT_EQ(csv_error("1,2,3\n1,2\n", 3), "3|sample: line 2: expected x,y,z (finite numbers), got '1,2'");
  EXPECT_EQ(csv_error("0.5,0.5,0.5\n", 2), "3|sample: line 1: expected s,t (finite numbers), got '0.5,0.5,0.5'");
  EXPECT_EQ(csv_error("s,t\n1,\n", 2), "3|sample: line 2: expected s,t (finite numbers), got '1,'");
  EXPECT_EQ(csv_error("1,,2\n", 3), "3|sample: line 1: expected x,y,z (finite numbers), got '1,,2'");
  EXPECT_EQ(csv_error("1,2\ns,t\n", 2), "3|sample: line 2: expected s,t (finite numbers), got 's,t'");  // a header only first
  EXPECT_EQ(csv_error("1,2x\n", 2), "3|sample: line 1: expected s,t (finite numbers), got '1,2x'");
}

TEST(SampleCsv, NonFiniteAndOverflowingNumbersAreRejected) {
  for (const char* bad : {"nan,0", "0,inf", "-INF,0", "1e39,0", "0,-1e400", "0,NaN(0x1)"}) {
    SCOPED_TRACE(bad);
    // (after a first line: a first line starting with a letter, as "nan", is a header)
    EXPECT_NE(csv_error("0,0\n" + std::string(bad) + "\n", 2).find("3|sample: line 2: expected s,t (finite numbers)"),
              std::string::npos);
  }
  EXPECT_EQ(csv("3.4e38,-3.4e38\n1e-50,0\n", 2).size(), 2u);  // the largest floats and underflow are fine
}

TEST(SampleCsv, ControlCharactersAndLongLinesStayOnOneLine) {
  const std::string junk("a\x01" "b\x1b" "c\r\x7f");  // the error shows a?b?c??
  const std::string e = csv_error("1,2\n" + junk + "\n", 2);
  EXPECT_EQ(e, "3|sample: line 2: expected s,t (finite numbers), got 'a?b?c?" "?'");
  EXPECT_EQ(e.find('\n'), std::string::npos);
  const std::string long_number(100, '1');
  EXPECT_NE(csv_error(long_number + ",1\n", 2).find("got '" + std::string(40, '1') + "...'"), std::string::npos);
  cgprog::SampleCsvLimits limits;
  limits.max_line_length = 16;
  EXPECT_EQ(csv_error("1,2\n" + std::string(17, '1') + "\n", 2, limits), "3|sample: line 2: longer than 16 characters");
  EXPECT_EQ(csv(std::string(14, '1') + ",1\n", 2, limits).size(), 1u);  // exactly 16 characters
  // A NUL byte inside a number is not the end of the number.
  EXPECT_NE(csv_error(std::string("1,2\0" "5\n", 5), 2).find("3|sample: line 1"), std::string::npos);
}

TEST(SampleCsv, RowLimit) {
  cgprog::SampleCsvLimits limits;
  limits.max_rows = 3;
  EXPECT_EQ(csv("1,1\n2,2\n3,3\n", 2, limits).size(), 3u);
  EXPECT_EQ(csv_error("1,1\n2,2\n\n3,3\n4,4\n", 2, limits), "3|sample: line 5: more than 3 coordinates");
}

TEST(SampleCsv, ArgumentsUseTheSameRules) {
  EXPECT_EQ(cgprog::parse_sample_coord("1,0.5,0.25", 3, "argument 1"), (cgprog::SampleCoord{1.0f, 0.5f, 0.25f}));
  try {
    cgprog::parse_sample_coord("1,nan", 2, "argument 2");
    FAIL() << "no error";
  } catch (const cgprog::CommandError& e) {
    EXPECT_EQ(e.exit_code, cgprog::kExitInput);
    EXPECT_STREQ(e.what(), "sample: argument 2: expected s,t (finite numbers), got '1,nan'");
  }
}

TEST_F(Cmd, SampleRejectsNonFiniteCoordinatesAndLod) {
  auto r = run_cli({"sample", "--cube", "8"}, "1,0,0\nnan,0,0\n");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("line 2: expected x,y,z (finite numbers), got 'nan,0,0'"), std::string::npos) << r.err;
  r = run_cli({"sample", "--brick", "16", "--lod", "nan", "0.5,0.5"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--lod must be a finite number"), std::string::npos) << r.err;
  r = run_cli({"sample", "--brick", "16", "--wrap", "repeat", "--filter", "nearest"}, "3.4e38,-3.4e38\n1e30,0.5\n");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(csv_rows(r.out).size(), 2u);
}
