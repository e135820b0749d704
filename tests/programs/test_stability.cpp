// The numerical stability catalogue (issue #7, programs/stability.h): every case passes the
// expectation written for it; no NaN/Inf reaches the framebuffer from finite inputs; each method
// stays within its stated bound wherever it claims to work; the cube map's tie rule holds on
// edges, corners and one ulp either side; and `cgpipe stability` works as documented.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "programs/stability.h"
#include "textures/sampler.h"

#ifndef CGPIPE_BIN
#error "CGPIPE_BIN must name the cgpipe binary ($<TARGET_FILE:cgpipe>)"
#endif

namespace {

namespace fs = std::filesystem;
using cgprog::Expect;
using cgprog::StabilityCase;
using cgprog::StabilityReport;

const StabilityReport& report() {
  static const StabilityReport r = cgprog::run_stability();
  return r;
}

std::string describe(const StabilityCase& c) {
  return c.name + ": input " + c.input + " -> " + c.got.result + " (error " + std::to_string(c.got.error) +
         ", finite " + (c.got.finite ? "yes" : "no") + ", holds " + (c.got.holds ? "yes" : "no") + " " + c.got.note +
         "); expected " + c.expect.text;
}

TEST(Stability, CatalogueCoversEveryGroupOfTheIssue) {
  const auto& r = report();
  std::set<std::string> groups;
  for (const auto& c : r.cases) groups.insert(c.group);
  for (const auto& g : cgprog::stability_groups()) EXPECT_TRUE(groups.count(g)) << g;
  EXPECT_GT(r.cases.size(), 300u);
  std::set<std::string> names;
  for (const auto& c : r.cases) EXPECT_TRUE(names.insert(c.name).second) << "duplicate case name " << c.name;
  // Fast and deterministic: well under a few seconds, and the same results twice.
  EXPECT_LT(r.seconds, 3.0);
  const StabilityReport again = cgprog::run_stability();
  ASSERT_EQ(again.cases.size(), r.cases.size());
  for (size_t i = 0; i < r.cases.size(); ++i) {
    EXPECT_EQ(again.cases[i].got.result, r.cases[i].got.result) << r.cases[i].name;
    EXPECT_EQ(again.cases[i].pass, r.cases[i].pass) << r.cases[i].name;
  }
}

TEST(Stability, EveryCasePassesItsWrittenExpectation) {
  for (const auto& c : report().cases) EXPECT_TRUE(c.pass) << describe(c);
  EXPECT_EQ(report().failed(), 0);
}

TEST(Stability, EveryExpectationIsStated) {
  for (const auto& c : report().cases) {
    EXPECT_FALSE(c.expect.text.empty()) << c.name;
    EXPECT_FALSE(c.input.empty()) << c.name;
    EXPECT_FALSE(c.method.empty()) << c.name;
    if (c.expect.kind == Expect::Accurate) {
      EXPECT_FALSE(c.expect.unit.empty()) << c.name;
      EXPECT_TRUE(std::isfinite(c.expect.bound) && c.expect.bound >= 0) << c.name;
    }
  }
}

TEST(Stability, NoNonFiniteValueReachesTheFramebufferFromFiniteInputs) {
  int draws = 0;
  for (const auto& c : report().cases) {
    if (c.group != "raster") continue;
    ++draws;
    const bool finite_input = c.input.find("not a finite input") == std::string::npos;
    // Every draw — finite input or not — leaves only finite values in the colour and depth buffers.
    EXPECT_TRUE(c.got.finite) << describe(c);
    if (finite_input) {
      EXPECT_TRUE(c.pass) << describe(c);
    }
  }
  EXPECT_GE(draws, 18);
}

TEST(Stability, EachMethodWithinItsBoundWhereItClaimsToWork) {
  int accurate = 0;
  for (const auto& c : report().cases) {
    if (c.expect.kind != Expect::Accurate) continue;
    ++accurate;
    EXPECT_TRUE(c.got.finite) << describe(c);
    EXPECT_LE(c.got.error, c.expect.bound) << describe(c);
  }
  EXPECT_GT(accurate, 150);
}

TEST(Stability, DocumentedLimitationsAreExactlyAsDocumented) {
  // The brief's examples: Float's overflow is a documented fp32 result, Reference is scaled.
  const auto find = [](const std::string& name) -> const StabilityCase& {
    for (const auto& c : report().cases)
      if (c.name == name) return c;
    static StabilityCase none;
    ADD_FAILURE() << "no case " << name;
    return none;
  };
  const auto& f = find("vectors/huge-1e30/math:float");
  EXPECT_EQ(f.expect.kind, Expect::Documented);
  EXPECT_EQ(f.got.result, "(0, 0, 0)");
  EXPECT_TRUE(f.pass);
  const auto& r = find("vectors/huge-1e30/math:reference");
  EXPECT_EQ(r.expect.kind, Expect::Accurate);
  EXPECT_TRUE(r.pass) << describe(r);
  const auto& d = find("vectors/denormal-1e-40/math:reference");
  EXPECT_EQ(d.expect.kind, Expect::Accurate);
  EXPECT_TRUE(d.pass) << describe(d);
  const auto& inf = find("vectors/inf-x-neg-inf-y/math:reference");
  EXPECT_TRUE(inf.pass) << describe(inf);
  // The cube map never returns a non-finite value, whatever the input.
  for (const auto& c : report().cases)
    if (c.group == "vectors" && c.method.rfind("cube:", 0) == 0) {
      EXPECT_TRUE(c.got.finite) << describe(c);
    }
}

// The tie rule, independently of the catalogue: z before y before x, one ulp either side.
TEST(Stability, CubeFaceTieRule) {
  auto face = [](float x, float y, float z) { return tex::cube_face_coord(x, y, z).face; };
  const float up = std::nextafter(1.0f, 2.0f), down = std::nextafter(1.0f, 0.0f);
  EXPECT_EQ(face(1, 1, 1), 4);     // corner: Z
  EXPECT_EQ(face(-1, -1, -1), 5);  // corner: -Z
  EXPECT_EQ(face(1, 1, down), 2);  // z one ulp short: Y wins the x-y tie
  EXPECT_EQ(face(up, 1, 1), 0);    // x one ulp longer: X
  EXPECT_EQ(face(1, up, 1), 2);
  EXPECT_EQ(face(1, 1, up), 4);
  EXPECT_EQ(face(1, 1, 0), 2);     // xy edge: Y
  EXPECT_EQ(face(1, -1, 0), 3);
  EXPECT_EQ(face(down, 1, 0), 2);
  EXPECT_EQ(face(up, 1, 0), 0);
  EXPECT_EQ(face(1, 0, 1), 4);     // xz edge: Z
  EXPECT_EQ(face(up, 0, 1), 0);
  EXPECT_EQ(face(0, 1, -1), 5);    // yz edge: Z
  EXPECT_EQ(face(0, up, -1), 2);
  EXPECT_EQ(face(1, 0, -0.0f), 0); // a zero's sign does not matter
  EXPECT_EQ(face(0, 0, 0), 4);
  EXPECT_EQ(face(NAN, 1, 1), 4);
  int ties = 0;
  for (const auto& c : report().cases)
    if (c.group == "cube") {
      ++ties;
      EXPECT_TRUE(c.pass) << describe(c);
      EXPECT_EQ(c.got.error, 0.0) << describe(c);
    }
  EXPECT_GE(ties, 100);
}

TEST(Stability, ReportFormats) {
  const auto& r = report();
  const std::string md = cgprog::stability_markdown(r);
  EXPECT_NE(md.find("| case | group | input | method | result | error | finite | expected | bound | pass |"),
            std::string::npos);
  EXPECT_EQ(static_cast<size_t>(std::count(md.begin(), md.end(), '\n')), r.cases.size() + 6);  // + title, summary, header
  const auto j = nlohmann::json::parse(cgprog::stability_json(r));
  EXPECT_EQ(j["summary"]["cases"].get<size_t>(), r.cases.size());
  EXPECT_EQ(j["cases"].size(), r.cases.size());
  for (const auto& c : j["cases"]) {
    for (const char* k : {"name", "group", "input", "method", "expected", "result", "error", "finite", "pass"})
      EXPECT_TRUE(c.contains(k)) << k;
    EXPECT_TRUE(c["error"].is_null() || c["error"].is_number());
  }
  const std::string html = cgprog::stability_html_section(r);
  EXPECT_EQ(html.rfind("<section id=\"stability\">", 0), 0u);
  EXPECT_EQ(static_cast<size_t>(std::count(html.begin(), html.end(), '\n')), r.cases.size() + 6);
}

TEST(Stability, UnknownGroupThrows) {
  EXPECT_THROW(cgprog::run_stability({"vectors", "nope"}), std::invalid_argument);
  const auto r = cgprog::run_stability({"cube"});
  ASSERT_FALSE(r.cases.empty());
  for (const auto& c : r.cases) EXPECT_EQ(c.group, "cube");
}

// ---- the command line ----------------------------------------------------------------------------

struct CliResult {
  int rc = -1;
  std::string out, err;
};

class StabilityCli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("cgpipe-stability-" + std::to_string(::getpid()) + "-" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  CliResult run(const std::string& args) const {
    const fs::path out = dir / ".stdout", err = dir / ".stderr";
    const std::string cmd = std::string("'") + CGPIPE_BIN + "' " + args + " >'" + out.string() + "' 2>'" +
                            err.string() + "'";
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
};

TEST_F(StabilityCli, JsonOutput) {
  const fs::path json = dir / "s.json";
  const CliResult r = run("stability --cases vectors,raster --json '" + json.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("| case | group |"), std::string::npos);  // the Markdown table on stdout
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["summary"]["failed"].get<int>(), 0);
  EXPECT_EQ(j["summary"]["groups"], nlohmann::json::array({"vectors", "raster"}));
  bool raster = false;
  for (const auto& c : j["cases"]) {
    raster = raster || c["group"] == "raster";
    EXPECT_TRUE(c["group"] == "vectors" || c["group"] == "raster");
    EXPECT_TRUE(c["pass"].get<bool>()) << c["name"];
  }
  EXPECT_TRUE(raster);
  // No temporary file is left beside the output.
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "s.json");
}

// `--json -`: the JSON report on stdout, in place of the Markdown table; no file is written.
TEST_F(StabilityCli, JsonToStdout) {
  const CliResult r = run("stability --cases cube --json -");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find("| case |"), std::string::npos);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["summary"]["groups"], nlohmann::json::array({"cube"}));
  EXPECT_GT(j["cases"].size(), 0u);
  EXPECT_FALSE(fs::exists("-"));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(StabilityCli, OutputFolderAndQuiet) {
  const CliResult r = run("stability -q --cases cube --markdown '" + (dir / "t.md").string() + "' -o '" +
                    (dir / "rep").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(slurp(dir / "t.md").find("| case |"), std::string::npos);
  EXPECT_NE(slurp(dir / "rep" / "index.html").find("<section id=\"stability\">"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "rep" / "stability.json"));
  EXPECT_TRUE(fs::exists(dir / "rep" / "stability.md"));
}

TEST_F(StabilityCli, BadFlagsAreUsageErrors) {
  CliResult r = run("stability --no-such-flag");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_EQ(r.err.rfind("cgpipe: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--no-such-flag"), std::string::npos) << r.err;
  r = run("stability --cases vectors,bogus");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("unknown group 'bogus'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("heightfield"), std::string::npos) << r.err;  // lists the valid groups
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(StabilityCli, UnwritableOutputIsAnOutputError) {
  const CliResult r = run("stability --json '" + (dir / "missing" / "s.json").string() + "'");
  EXPECT_EQ(r.rc, 4) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());  // checked before anything runs
}

}  // namespace
