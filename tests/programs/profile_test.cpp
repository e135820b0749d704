// `cgpipe profile`: the error figures are measured on the fragments a scene really produces, each
// method lands where its precision says, and the HTML report loads in a real headless browser.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <utility>

#include "programs/profile.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A fresh folder for one test's output, removed with everything in it when the test is done.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("cgpipe-test-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The row of a method by its canonical label; fails the test (not the process) when missing.
const json& method(const json& scene, const std::string& label) {
  static const json missing = json::object();
  for (const auto& m : scene["methods"])
    if (m["method"] == label) return m;
  ADD_FAILURE() << "no row for method " << label;
  return missing;
}

/// A small profile shared by the tests below (rendered once).
struct SmallProfile {
  TempDir folder{"profile"};  // removed at exit, after the last test that reads it
  fs::path dir = folder.path;
  json report;
  SmallProfile() {
    cgprog::ProfileOptions o;
    o.scenes = {"wall", "specular-wall"};
    o.size = 96;
    o.repeats = 2;
    o.threads = 2;
    o.methods = cgprog::parse_methods(
        "cube:32:linear:rgb8:toolkit,cube:32:nearest:rgb8:toolkit,cube:256:linear:rgb16,math:float,math:half,"
        "math:none");
    o.out_dir = dir.string();
    rows = cgprog::run_profile(o);
    report = json::parse(slurp(dir / "profile.json"));
  }
  int rows = 0;
};

const SmallProfile& small() {
  static SmallProfile p;
  return p;
}

}  // namespace

TEST(ProfileMethods, ParseAndLabel) {
  const auto m = cgprog::parse_methods("cube:64:nearest:rgb16:hardware:seamless,math:half,rsqrt");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].cube.size, 64);
  EXPECT_EQ(m[0].cube.format, tex::Format::RGB16);
  EXPECT_EQ(m[0].cube.sampler.mag_filter, tex::Filter::Nearest);
  EXPECT_EQ(m[0].cube.sampler.precision, tex::Precision::Hardware);
  EXPECT_TRUE(m[0].cube.sampler.seamless);
  EXPECT_EQ(m[1].label, "math:half");
  EXPECT_EQ(m[2].label, "math:rsqrt");
  EXPECT_THROW(cgprog::parse_methods("cube:0"), cgprog::SceneError);
  EXPECT_THROW(cgprog::parse_methods("cube:32:bilinear"), cgprog::SceneError);
  EXPECT_THROW(cgprog::parse_methods("math:sqrt"), cgprog::SceneError);
  EXPECT_THROW(cgprog::parse_methods(""), cgprog::SceneError);
  EXPECT_GE(cgprog::default_methods().size(), 10u);
}

TEST(Profile, SitesAreTheTexCubeInputsOfEachProgram) {
  EXPECT_EQ(cgprog::profile_sites(cgprog::builtin_scene("wall")), std::vector<std::string>{"lightDir"});
  EXPECT_EQ(cgprog::profile_sites(cgprog::builtin_scene("specular-wall")),
            (std::vector<std::string>{"lightDirection", "halfAngle"}));
}

TEST(Profile, WritesEveryRowAndFile) {
  const auto& p = small();
  EXPECT_EQ(p.rows, 2 * 6);
  ASSERT_EQ(p.report["scenes"].size(), 2u);
  EXPECT_TRUE(fs::exists(p.dir / "profile.csv"));
  EXPECT_TRUE(fs::exists(p.dir / "index.html"));
  // One CSV line per (scene, method, site) plus the header: wall 1 site, specular wall 2.
  std::ifstream csv(p.dir / "profile.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 1 + 6 * 1 + 6 * 2);
  for (const auto& s : p.report["scenes"]) {
    EXPECT_GT(s["covered_pixels"].get<int>(), 96 * 96 / 10) << s["scene"];
  }
}

TEST(Profile, NoImagesWritesTheSameFiguresWithoutImages) {
  const TempDir folder("profile-noimg");
  const fs::path& dir = folder.path;
  cgprog::ProfileOptions o;
  o.scenes = {"wall"};
  o.size = 96;
  o.timing = false;
  o.images = false;
  o.methods = cgprog::parse_methods("cube:32:linear:rgb8:toolkit,math:half");
  o.out_dir = dir.string();
  ASSERT_EQ(cgprog::run_profile(o), 2);
  EXPECT_FALSE(fs::exists(dir / "img"));
  const json r = json::parse(slurp(dir / "profile.json"));
  const json& with = small().report["scenes"][0]["methods"];
  const json& without = r["scenes"][0]["methods"];
  ASSERT_EQ(without.size(), 2u);
  int compared = 0;
  for (const auto& m : without) {
    EXPECT_TRUE(m["sites"]["lightDir"]["heatmap"].is_null());
    EXPECT_TRUE(m["image"]["diff_image"].is_null());
    // The error figures do not depend on whether images are written (same scene, size, method).
    for (const auto& w : with)
      if (w["method"] == m["method"]) {
        ++compared;
        EXPECT_EQ(w["sites"]["lightDir"]["angular_error_deg"], m["sites"]["lightDir"]["angular_error_deg"]);
      }
  }
  EXPECT_EQ(compared, 2);
  EXPECT_NE(slurp(dir / "index.html").find("--no-images"), std::string::npos);
  EXPECT_EQ(slurp(dir / "index.html").find("data:image/png"), std::string::npos);
}

TEST(Profile, ErrorsRankAsTheirPrecision) {
  const auto& p = small();
  for (const auto& s : p.report["scenes"]) {
    for (const auto& site : s["sites"]) {
      const std::string k = site.get<std::string>();
      auto stat = [&](const std::string& label, const char* which) {
        return method(s, label).value(json::json_pointer("/sites/" + k + "/angular_error_deg/" + which), 1e9);
      };
      auto mean = [&](const std::string& label) { return stat(label, "mean"); };
      auto max = [&](const std::string& label) { return stat(label, "max"); };
      // fp32 normalize: within a few ulps of the reference, far below any cube map.
      EXPECT_LT(max("math:float"), 1e-4) << k;
      // A 32² RGB8 cube: each byte step is ~0.45°; bilinear weights keep errors under ~1.5°.
      EXPECT_GT(mean("cube:32:linear:rgb8:toolkit:exact"), 0.02) << k;
      EXPECT_LT(max("cube:32:linear:rgb8:toolkit:exact"), 3.0) << k;
      // NEAREST on a 32² face: up to half a texel (≈1.4°) of direction error; worse than LINEAR.
      EXPECT_GT(mean("cube:32:nearest:rgb8:toolkit:exact"), mean("cube:32:linear:rgb8:toolkit:exact")) << k;
      // fp16 normalize: ~11 bits, i.e. around 0.03° at most.
      EXPECT_LT(max("math:half"), 0.2) << k;
      EXPECT_GT(mean("math:half"), mean("math:float")) << k;
      // A 256² RGB16 cube is far better than the 32² RGB8 one.
      EXPECT_LT(mean("cube:256:linear:rgb16:round:exact"), mean("cube:32:linear:rgb8:toolkit:exact") / 4) << k;
      // Unnormalized: direction exact, length wrong. The light vectors are long (the light is metres
      // away); C8E3v normalizes halfAngle per vertex, so interpolated it is only a little short of 1.
      const json& none = method(s, "math:none");
      EXPECT_LT(none.value(json::json_pointer("/sites/" + k + "/angular_error_deg/max"), 1e9), 1e-4);
      EXPECT_GT(none.value(json::json_pointer("/sites/" + k + "/length_error/max"), 0.0), k == "halfAngle" ? 1e-3 : 1.0);
    }
    // The image rendered with fp32 normalize is the reference image within one level.
    EXPECT_LE(method(s, "math:float").value("/image/max_levels"_json_pointer, 1e9), 1.0);
    EXPECT_GT(method(s, "cube:32:nearest:rgb8:toolkit:exact").value("/image/share_differ"_json_pointer, 0.0), 0.0);
    // A cube map fetches texels, math does not.
    EXPECT_GT(method(s, "cube:32:linear:rgb8:toolkit:exact").value("texels_per_vector", 0.0), 3.9);
    EXPECT_EQ(method(s, "math:float").value("texels_per_vector", 1.0), 0.0);
  }
}

TEST(Profile, TimingsArePositiveMediansWithSpread) {
  const auto& p = small();
  for (const auto& s : p.report["scenes"])
    for (const auto& m : s["methods"]) {
      const auto& t = m["frame_ns_per_fragment"]["threads_1"];
      EXPECT_GT(t["median"].get<double>(), 0.0);
      EXPECT_LE(t["min"].get<double>(), t["median"].get<double>());
      EXPECT_GE(t["max"].get<double>(), t["median"].get<double>());
      EXPECT_EQ(t["samples"].get<int>(), 2);
      EXPECT_GT(m["normalize_ns_per_vector"]["median"].get<double>(), 0.0);
      // Ratios to math:float, measured alternately: positive, two samples, ordered quantiles.
      for (const char* k : {"frame_threads_1", "normalize"}) {
        const auto& r = m["ratio_to_math_float"][k];
        EXPECT_GT(r["min"].get<double>(), 0.0) << k;
        EXPECT_LE(r["min"].get<double>(), r["median"].get<double>()) << k;
        EXPECT_EQ(r["samples"].get<int>(), 2) << k;
      }
    }
}

// Each frame sample averages enough frames for about 10 ms, 1 … 50 of them.
TEST(Profile, FramesPerSampleCoverAboutTenMilliseconds) {
  EXPECT_EQ(cgprog::frames_per_sample(0.1), 50);  // 100 would be 10 ms: capped
  EXPECT_EQ(cgprog::frames_per_sample(0.25), 40);
  EXPECT_EQ(cgprog::frames_per_sample(3.0), 4);    // ceil(3.33)
  EXPECT_EQ(cgprog::frames_per_sample(10.0), 1);
  EXPECT_EQ(cgprog::frames_per_sample(250.0), 1);
  EXPECT_EQ(cgprog::frames_per_sample(0.0), 50);
  EXPECT_EQ(cgprog::frames_per_sample(std::nan("")), 50);
}

// An all-threads sample is the median of its frames: frames slowed by another process (a few of
// a sample's 10 or so on a shared machine) do not move it, where they moved the mean.
TEST(Profile, AllThreadsSampleIsTheMedianOfItsFrames) {
  EXPECT_EQ(cgprog::all_threads_sample({}), 0.0);
  EXPECT_EQ(cgprog::all_threads_sample({7.0}), 7.0);
  EXPECT_EQ(cgprog::all_threads_sample({5.0, 1.0, 100.0}), 5.0);
  EXPECT_EQ(cgprog::all_threads_sample({4.0, 1.0, 2.0, 100.0}), 3.0);  // (2 + 4) / 2
  // Ten frames at 3.0 ns a fragment, four of them slowed to 4.5: the median stays 3.0 (their mean
  // would be 3.6).
  std::vector<double> frames(10, 3.0);
  for (int i : {1, 4, 5, 8}) frames[static_cast<size_t>(i)] = 4.5;
  EXPECT_EQ(cgprog::all_threads_sample(frames), 3.0);
}

// The report says how many frames and passes each sample took (measured, so only their range is
// certain here).
TEST(Profile, ReportsFramesAndPassesPerSample) {
  const auto& p = small();
  for (const auto& s : p.report["scenes"])
    for (const auto& m : s["methods"]) {
      const auto& k = m["per_sample"];
      for (const char* f : {"frames_threads_1", "frames_threads_all"}) {
        EXPECT_GE(k[f].get<int>(), 1) << f << " " << m["method"];
        EXPECT_LE(k[f].get<int>(), 50) << f;
      }
      EXPECT_GE(k["normalize_passes"].get<int>(), 1) << m["method"];
      EXPECT_LE(k["normalize_passes"].get<int>(), 1000) << m["method"];
    }
}

// math:float against itself: the alternating measurement gives a ratio near 1 (a loose band: the
// two frames of a pair are the same work, so only noise separates them).
TEST(Profile, MathFloatRatioToItselfIsAboutOne) {
  const auto& p = small();
  int seen = 0;
  for (const auto& s : p.report["scenes"])
    for (const auto& m : s["methods"]) {
      if (m["method"] != "math:float") continue;
      ++seen;
      const double r = m["ratio_to_math_float"]["normalize"]["median"].get<double>();
      EXPECT_GT(r, 0.5);
      EXPECT_LT(r, 2.0);
    }
  EXPECT_EQ(seen, 2);
}

namespace {

/// Loads DIR/index.html in headless Chromium; the DOM after its scripts ran, and the console log.
struct LoadedPage {
  std::string dom, log;
  bool ok = false;
};
LoadedPage load_in_chromium(const fs::path& dir) {
  const TempDir chromium_profile("chromium-profile");
  const fs::path dom = dir / "dom.html", log = dir / "chromium.log";
  const std::string cmd =
      "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync --enable-logging=stderr --v=0 "
      "--user-data-dir=" + chromium_profile.path.string() + " --dump-dom 'file://" + (dir / "index.html").string() +
      "' > " + dom.string() + " 2> " + log.string();
  LoadedPage page;
  page.ok = std::system(cmd.c_str()) == 0;
  page.dom = slurp(dom);
  page.log = slurp(log);
  return page;
}

/// Column `name` of every data line of a profile CSV.
std::vector<std::string> csv_column(const fs::path& csv, const std::string& name) {
  std::ifstream f(csv);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  std::getline(f, line);
  const auto header = split(line);
  const size_t k = static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  std::vector<std::string> out;
  while (std::getline(f, line)) {
    const auto cells = split(line);
    out.push_back(k < cells.size() ? cells[k] : "<missing>");
  }
  return out;
}

/// bench/programs/compare_profiles.py A B: its exit status and standard output.
std::pair<int, std::string> compare_profiles(const fs::path& a, const fs::path& b, const fs::path& out) {
  const std::string cmd = std::string("python3 '") + CGPIPE_COMPARE_PROFILES + "' '" + a.string() + "' '" +
                          b.string() + "' > '" + out.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out)};
}

/// The small profile's options for the interruption tests (wall and specular wall at 96², as
/// small(), with three of its methods), interrupted where `arm` sets a hook to.
json interrupted_profile(const TempDir& folder, int& rows, int& timed,
                         const std::function<void(cgprog::ProfileOptions&)>& arm) {
  cgprog::ProfileOptions o;
  o.scenes = {"wall", "specular-wall"};
  o.size = 96;
  o.repeats = 3;
  o.threads = 2;
  o.methods = cgprog::parse_methods("cube:32:linear:rgb8:toolkit,math:float,math:half");
  o.out_dir = folder.path.string();
  arm(o);
  rows = cgprog::run_profile(o, &timed);
  const bool was = cgprog::profile_interrupted();
  cgprog::profile_clear_interrupt();  // for the tests that run after this one
  EXPECT_TRUE(was);
  return json::parse(slurp(folder.path / "profile.json"));
}

}  // namespace

// Ctrl-C during the error figures (here: once the specular wall's first method has its errors):
// every method done so far is written with its error figures, identical to an uninterrupted run's,
// and without timing (null in the JSON, empty in the CSV, "not timed" and no plot in the page,
// which still passes its own check in a real browser).
TEST(Profile, InterruptedDuringTheErrorsKeepsThemWithoutTiming) {
  const TempDir folder("profile-int-errors");
  int rows = 0, timed = -1;
  const json r = interrupted_profile(folder, rows, timed, [](cgprog::ProfileOptions& o) {
    o.after_method_errors = [](const std::string& scene, size_t method) {
      if (scene == "specular-wall" && method == 0) cgprog::profile_interrupt();
    };
  });
  EXPECT_EQ(rows, 3 + 1);
  EXPECT_EQ(timed, 0);
  EXPECT_TRUE(r["interrupted"].get<bool>());
  EXPECT_EQ(r["rows"], 4);
  EXPECT_EQ(r["timed_rows"], 0);
  ASSERT_EQ(r["scenes"].size(), 2u);
  EXPECT_EQ(r["scenes"][0]["methods"].size(), 3u);
  ASSERT_EQ(r["scenes"][1]["methods"].size(), 1u);
  const json& full = small().report;
  int compared = 0;
  for (size_t si = 0; si < 2; ++si)
    for (const auto& m : r["scenes"][si]["methods"]) {
      SCOPED_TRACE(m["method"].get<std::string>());
      EXPECT_FALSE(m["timed"].get<bool>());
      EXPECT_TRUE(m["frame_ns_per_fragment"]["threads_1"].is_null());
      EXPECT_TRUE(m["frame_ns_per_fragment"]["threads_all"].is_null());
      EXPECT_TRUE(m["normalize_ns_per_vector"].is_null());
      EXPECT_TRUE(m["ratio_to_math_float"]["frame_threads_1"].is_null());
      EXPECT_TRUE(m["per_sample"].is_null());
      const json& same = method(full["scenes"][si], m["method"].get<std::string>());
      EXPECT_EQ(m["sites"], same["sites"]);
      EXPECT_EQ(m["image"]["max_levels"], same["image"]["max_levels"]);
      EXPECT_EQ(m["image"]["share_differ"], same["image"]["share_differ"]);
      ++compared;
    }
  EXPECT_EQ(compared, 4);
  // CSV: a line per (scene, method, site), the error columns filled, the timing columns empty.
  const auto angle = csv_column(folder.path / "profile.csv", "angle_max_deg");
  const auto frame = csv_column(folder.path / "profile.csv", "frame_ns_per_frag_1t");
  const auto ratio = csv_column(folder.path / "profile.csv", "normalize_ratio");
  ASSERT_EQ(angle.size(), 3u * 1 + 1u * 2);
  for (size_t i = 0; i < angle.size(); ++i) {
    EXPECT_FALSE(angle[i].empty()) << i;
    EXPECT_EQ(frame[i], "") << i;
    EXPECT_EQ(ratio[i], "") << i;
  }
  const std::string html = slurp(folder.path / "index.html");
  EXPECT_NE(html.find("not timed"), std::string::npos);
  EXPECT_NE(html.find("4 rows have no timing"), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
  const LoadedPage page = load_in_chromium(folder.path);
  ASSERT_TRUE(page.ok) << page.log;
  EXPECT_NE(page.dom.find("data-report-ok=\"yes\""), std::string::npos);
  EXPECT_EQ(page.log.find("Uncaught"), std::string::npos) << page.log;
  // compare_profiles.py against the full run: the four common rows have the same error figures,
  // and no timing to compare (no table).
  const auto [rc, out] =
      compare_profiles(small().dir / "profile.json", folder.path / "profile.json", folder.path / "compare.txt");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("4 rows in common, 4 of them without timing"), std::string::npos) << out;
  EXPECT_NE(out.find("error figures identical: yes"), std::string::npos) << out;
  EXPECT_EQ(out.find("| figure |"), std::string::npos) << out;
}

// compare_profiles.py on a report against itself: every row of every figure within the tolerance,
// the same error figures; and exit status 2 for a file that is not a report.
TEST(Profile, CompareProfilesAgreesWithItselfAndRefusesOtherFiles) {
  const auto& p = small();
  const auto [rc, out] = compare_profiles(p.dir / "profile.json", p.dir / "profile.json", p.dir / "self.txt");
  EXPECT_EQ(rc, 0) << out;
  for (const char* figure : {"| frame, 1 thread (ns/fragment) | 12/12 |", "| normalize (ns/vector) | 12/12 |",
                             "| normalize ratio to math:float | 12/12 |"})
    EXPECT_NE(out.find(figure), std::string::npos) << figure << "\n" << out;
  EXPECT_NE(out.find("error figures identical: yes"), std::string::npos) << out;
  const auto [bad, why] = compare_profiles(p.dir / "profile.json", p.dir / "profile.csv", p.dir / "bad.txt");
  EXPECT_EQ(bad, 2) << why;
  EXPECT_NE(why.find("is not a readable profile report"), std::string::npos) << why;
}

// Ctrl-C during the timing (here: at the end of the first of three rounds): every row is timed,
// with the one sample it has.
TEST(Profile, InterruptedDuringTheRoundsKeepsTheSampledRows) {
  const TempDir folder("profile-int-rounds");
  int rows = 0, timed = -1;
  const json r = interrupted_profile(folder, rows, timed, [](cgprog::ProfileOptions& o) {
    o.after_round = [](int round) {
      if (round == 0) cgprog::profile_interrupt();
    };
  });
  EXPECT_EQ(rows, 6);
  EXPECT_EQ(timed, 6);
  EXPECT_EQ(r["timed_rows"], 6);
  for (const auto& s : r["scenes"])
    for (const auto& m : s["methods"]) {
      EXPECT_TRUE(m["timed"].get<bool>()) << m["method"];
      EXPECT_EQ(m["frame_ns_per_fragment"]["threads_1"]["samples"], 1) << m["method"];
      EXPECT_EQ(m["normalize_ns_per_vector"]["samples"], 1) << m["method"];
      EXPECT_GT(m["frame_ns_per_fragment"]["threads_1"]["median"].get<double>(), 0.0) << m["method"];
    }
  for (const auto& v : csv_column(folder.path / "profile.csv", "frame_ns_per_frag_1t")) EXPECT_FALSE(v.empty());
}

TEST(Profile, HtmlReportLoadsInHeadlessChromium) {
  const auto& p = small();
  const LoadedPage page = load_in_chromium(p.dir);
  ASSERT_TRUE(page.ok) << "chromium failed:\n" << page.log;
  const std::string &d = page.dom, &l = page.log;
  // The page's own self-check ran (scripts work) and found every plot and table complete.
  EXPECT_NE(d.find("data-report-ok=\"yes\""), std::string::npos);
  EXPECT_NE(d.find("<svg"), std::string::npos);
  EXPECT_NE(d.find("class=\"pareto-front\""), std::string::npos);
  EXPECT_NE(d.find("<table class=\"results\""), std::string::npos);
  EXPECT_NE(d.find("math:half"), std::string::npos);
  // No script errors on the console.
  EXPECT_EQ(l.find("Uncaught"), std::string::npos) << l;
}
