// End-to-end tests of the cgpipe command line: run the real binary (CGPIPE_BIN) and check exit
// codes, the one-line error messages, and the files written (or not written).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "programs/scene.h"
#include "textures/image_io.h"

#ifndef CGPIPE_BIN
#error "CGPIPE_BIN must name the cgpipe binary ($<TARGET_FILE:cgpipe>)"
#endif
#ifndef CGPIPE_TEST_DATA
#error "CGPIPE_TEST_DATA must name tests/programs/data"
#endif

extern char** environ;

namespace {

namespace fs = std::filesystem;

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
std::string data(const std::string& rel) { return (fs::path(CGPIPE_TEST_DATA) / rel).string(); }

class Cli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          ("cgpipe-cli-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" + info->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir, ec);
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  /// cgpipe ARGS (a shell word list), capturing stdout, stderr and the exit code.
  /// Run cgpipe with `args`. unprivileged: as user 'nobody' even when the tests run as root (CI
  /// does), so folder permissions really stop it.
  Result run(const std::string& args, bool unprivileged = false) const {
    const fs::path out = dir / ".stdout", err = dir / ".stderr";
    const std::string prefix =
        unprivileged && ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
    std::string cmd = prefix + quote(CGPIPE_BIN) + " " + args + " >" + quote(out.string()) + " 2>" + quote(err.string());
    int status = std::system(cmd.c_str());
    Result r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  /// Files in the test folder (not the captured output).
  std::vector<std::string> files(const fs::path& d) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

/// The error is one line "cgpipe: error: …" containing `part`.
void expect_error(const Result& r, int rc, const std::string& part) {
  EXPECT_EQ(r.rc, rc) << r.err;
  EXPECT_EQ(r.err.rfind("cgpipe: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(part), std::string::npos) << "expected '" << part << "' in: " << r.err;
}

TEST_F(Cli, UnknownSceneIsUsageErrorListingScenes) {
  Result r = run("run no-such-scene");
  expect_error(r, 2, "unknown scene 'no-such-scene'");
  for (const auto& name : cgprog::builtin_scene_names()) EXPECT_NE(r.err.find(name), std::string::npos) << name;
}

TEST_F(Cli, UnknownFlagIsUsageError) {
  expect_error(run("run wall --no-such-flag"), 2, "--no-such-flag");
  expect_error(run("frobnicate"), 2, "frobnicate");
  expect_error(run(""), 2, "subcommand");
}

TEST_F(Cli, UnknownFlagValueListsValidValues) {
  expect_error(run("run wall --lanes fast"), 2, "valid values: simd, scalar");
  expect_error(run("run wall --normalize maybe"), 2, "--normalize: unknown value 'maybe'");
  expect_error(run("run wall --filter blurry"), 2, "linear_mipmap_linear");
  expect_error(run("run wall --cube-format rgb9"), 2, "rgb8");
  expect_error(run("run wall --size big"), 2, "--size");
  expect_error(run("run wall --frames 5"), 2, "--frames");
  expect_error(run("run wall -o " + quote(path("x.jpg"))), 2, ".png or .exr");
  EXPECT_TRUE(files(dir).empty());
}

TEST_F(Cli, BadValuesAreInputErrors) {
  expect_error(run("run wall --size 0"), 3, "width");
  expect_error(run("run wall --size 20000x10"), 3, "width");
  expect_error(run("run wall --cube-size 0"), 3, "size");
}

/// The rows of an EXPECTED.tsv table: "input<TAB>exit code<TAB>substring of the error"; lines that
/// are empty or start with '#' are comments.
struct ExpectedRow {
  std::string input;
  int code = 0;
  std::string part;
};
std::vector<ExpectedRow> read_expected(const std::string& table_path) {
  std::ifstream table(table_path);
  EXPECT_TRUE(table) << table_path;
  std::vector<ExpectedRow> rows;
  for (std::string line; std::getline(table, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    ExpectedRow r;
    std::string code;
    std::getline(fields, r.input, '\t');
    std::getline(fields, code, '\t');
    std::getline(fields, r.part);
    r.code = std::stoi(code);
    rows.push_back(std::move(r));
  }
  return rows;
}

TEST_F(Cli, BadInputCorpus) {
  int rows = 0;
  for (const auto& [file, code, part] : read_expected(data("bad/EXPECTED.tsv"))) {
    SCOPED_TRACE(file);
    Result r = run("run " + quote(data("bad/" + file)) + " -o " + quote(path("x.png")));
    expect_error(r, code, part);
    EXPECT_NE(r.err.find(file), std::string::npos) << "the error must name the file: " << r.err;
    EXPECT_TRUE(files(dir).empty()) << file;
    ++rows;
  }
  EXPECT_GE(rows, 20);
}

/// "{data}/x.png" -> the bad-files folder, "{out}" -> the test's empty folder.
std::string expand(std::string text, const std::string& data_dir, const std::string& out_dir) {
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"{data}", data_dir}, {"{out}", out_dir}})
    for (size_t p; (p = text.find(key)) != std::string::npos;) text.replace(p, key.size(), value);
  return text;
}

// Bad images (truncated, corrupt, giant headers), meshes, flags and output folders
// (data/bad-files/EXPECTED.tsv): each ends with its exit code and one line naming the input.
TEST_F(Cli, BadFilesTable) {
  fs::create_directories(dir / "out");
  const std::string out_dir = (dir / "out").string();
  int rows = 0, failures = 0;
  for (const auto& [args, rc, part] : read_expected(data("bad-files/EXPECTED.tsv"))) {
    SCOPED_TRACE(args);
    Result r = run(expand(args, quote(data("bad-files")), quote(out_dir)));
    if (rc == 0) {
      EXPECT_EQ(r.rc, 0) << r.err;
    } else {
      expect_error(r, rc, expand(part, data("bad-files"), out_dir));
      EXPECT_TRUE(files(dir / "out").empty()) << "a failed run must leave nothing behind";
      ++failures;
    }
    for (const auto& name : files(dir / "out")) fs::remove_all(dir / "out" / name);
    ++rows;
  }
  EXPECT_GE(rows, 50);
  EXPECT_GE(failures, 40);
  // Nothing was written into the data folder (outputs under a regular file, render-all -o FILE).
  for (const auto& e : fs::directory_iterator(data("bad-files"))) {
    EXPECT_TRUE(e.is_regular_file()) << e.path();
    EXPECT_EQ(e.path().filename().string()[0] == '.', false) << "temporary left: " << e.path();
  }
}

TEST_F(Cli, MissingInputFilesAreNamed) {
  expect_error(run("run mesh --mesh " + quote(path("nothere.obj"))), 3, "nothere.obj");
  expect_error(run("run " + quote(path("nothere.json"))), 3, "nothere.json");
}

TEST_F(Cli, UnwritableOutputIsIoErrorAndWritesNothing) {
  expect_error(run("run wall -o " + quote(path("no-folder/x.png"))), 4, "no-folder");
  std::ofstream(path("a-file")) << "x";
  expect_error(run("run wall -o " + quote(path("a-file/x.png"))), 4, "a-file");
  expect_error(run("run wall --frames 0:2 -o " + quote(path("no-folder/f.png"))), 4, "no-folder");
  expect_error(run("run wall --dump depth --dump-file " + quote(path("no-folder/d.exr"))), 4, "no-folder");
  EXPECT_EQ(files(dir), std::vector<std::string>{"a-file"});
  // A read-only folder (run as 'nobody', since permissions do not stop root).
  fs::create_directories(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  expect_error(run("run wall -o " + quote(path("ro/x.png")), /*unprivileged=*/true), 4, "not writable");
  fs::permissions(dir / "ro", fs::perms::owner_all);
  EXPECT_TRUE(files(dir / "ro").empty());
}

TEST_F(Cli, ExistingOutputUntouchedAfterFailedRun) {
  const std::string out = path("x.png");
  std::ofstream(out) << "previous contents";
  expect_error(run("run " + quote(data("bad/unknown_key.json")) + " -o " + quote(out)), 3, "lightPositon");
  expect_error(run("run wall --dump no-such-buffer -o " + quote(out)), 2, "valid names");
  expect_error(run("run wall --dump depth --dump-file " + quote(path("no-folder/d.exr")) + " -o " + quote(out)), 4,
               "no-folder");
  EXPECT_EQ(slurp(out), "previous contents");
  EXPECT_EQ(files(dir), std::vector<std::string>{"x.png"});  // no temporaries either
}

TEST_F(Cli, UnknownDumpNameListsValidNames) {
  Result r = run("run wall --dump depth,no-such-buffer -o " + quote(path("x.png")));
  expect_error(r, 2, "no-such-buffer");
  EXPECT_NE(r.err.find("lightDir"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("depth"), std::string::npos) << r.err;
  EXPECT_TRUE(files(dir).empty());
  expect_error(run("run wall --dump depth"), 2, "--dump needs -o");
}

TEST_F(Cli, PrintSceneReadsBackIdentically) {
  for (const auto& name : cgprog::builtin_scene_names()) {
    SCOPED_TRACE(name);
    Result a = run("run " + name + " --print-scene");
    ASSERT_EQ(a.rc, 0) << a.err;
    ASSERT_TRUE(nlohmann::json::accept(a.out)) << a.out;
    const std::string file = path(name + ".json");
    std::ofstream(file) << a.out;
    Result b = run("run " + quote(file) + " --print-scene");
    ASSERT_EQ(b.rc, 0) << b.err;
    EXPECT_EQ(a.out, b.out);
  }
}

TEST_F(Cli, PrintSceneAppliesFlags) {
  Result r = run("run torus --size 64x48 --normalize math --precision hardware --frame 3 --print-scene");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 64);
  EXPECT_EQ(j["height"], 48);
  EXPECT_EQ(j["normalizeCube"]["method"], "math");
  EXPECT_EQ(j["normalMap"]["sampler"]["precision"], "hardware");
  EXPECT_EQ(j["animation"]["frame"], 3);
}

TEST_F(Cli, ScenesListsEveryBuiltin) {
  Result r = run("scenes");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const auto& name : cgprog::builtin_scene_names()) {
    EXPECT_TRUE(r.out.rfind(name + " ", 0) == 0 || r.out.find("\n" + name + " ") != std::string::npos) << name;
    EXPECT_NE(r.out.find(cgprog::builtin_scene(name).fragment_program), std::string::npos) << name;
  }
  Result j = run("scenes --json");
  ASSERT_EQ(j.rc, 0) << j.err;
  auto list = nlohmann::json::parse(j.out);
  ASSERT_EQ(list.size(), cgprog::builtin_scene_names().size());
  EXPECT_EQ(list[0]["name"], cgprog::builtin_scene_names()[0]);
}

TEST_F(Cli, RunWallWritesA400x400Png) {
  Result r = run("run wall -o " + quote(path("x.png")));
  ASSERT_EQ(r.rc, 0) << r.err;
  tex::ImageData img = tex::read_image(path("x.png"));
  EXPECT_EQ(img.width, 400);
  EXPECT_EQ(img.height, 400);
  EXPECT_EQ(img.channels, 3);
  // The top-left corner shows the clear colour (26, 77, 153).
  EXPECT_NEAR(img.at(0, 0, 0) * 255.0f, 26.0f, 0.5f);
  EXPECT_NEAR(img.at(0, 0, 1) * 255.0f, 77.0f, 0.5f);
  EXPECT_NEAR(img.at(0, 0, 2) * 255.0f, 153.0f, 0.5f);
  EXPECT_EQ(files(dir), std::vector<std::string>{"x.png"});
}

TEST_F(Cli, SizeAlphaAndExr) {
  ASSERT_EQ(run("run wall --size 64x32 --alpha -o " + quote(path("a.png"))).rc, 0);
  tex::ImageData a = tex::read_image(path("a.png"));
  EXPECT_EQ(a.width, 64);
  EXPECT_EQ(a.height, 32);
  EXPECT_EQ(a.channels, 4);
  ASSERT_EQ(run("run wall --size 48 -o " + quote(path("c.exr"))).rc, 0);
  tex::ImageData c = tex::read_image(path("c.exr"));
  EXPECT_EQ(c.width, 48);
  EXPECT_EQ(c.channels, 4);
  EXPECT_NEAR(c.at(0, 0, 0), 0.1f, 0.003f);  // the clear colour, as float
}

TEST_F(Cli, DumpWritesNamedExrLayers) {
  Result r = run("run wall --dump depth,lightDir -o " + quote(path("x.png")));
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_TRUE(fs::exists(path("x.dump.exr")));
  EXPECT_GT(fs::file_size(path("x.dump.exr")), 0u);
  tex::ImageData d = tex::read_image(path("x.dump.exr"));
  EXPECT_EQ(d.width, 400);
  EXPECT_EQ(d.height, 400);
  EXPECT_EQ(d.channels, 4);
  if (!d.channel_names.empty()) {
    for (const char* c : {"depth.Z", "lightDir.x", "lightDir.y", "lightDir.z"})
      EXPECT_NE(std::find(d.channel_names.begin(), d.channel_names.end(), c), d.channel_names.end()) << c;
  }
  ASSERT_EQ(run("run wall --size 32 --dump color,normalMapTexCoord --dump-file " + quote(path("d.exr"))).rc, 0);
  tex::ImageData e = tex::read_image(path("d.exr"));
  EXPECT_EQ(e.channels, 6);
  EXPECT_EQ(files(dir), (std::vector<std::string>{"d.exr", "x.dump.exr", "x.png"}));
}

TEST_F(Cli, FrameRangeWritesNumberedFiles) {
  fs::create_directories(dir / "seq");
  Result r = run("run wall --size 32 --frames 1:3 --stats -o " + quote(path("seq/f.png")));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(files(dir / "seq"), (std::vector<std::string>{"f_0001.png", "f_0002.png", "f_0003.png"}));
  auto stats = nlohmann::json::parse(r.out);
  ASSERT_EQ(stats.size(), 3u);
  EXPECT_EQ(stats[0]["frame"], 1);
}

TEST_F(Cli, ExplainWithoutOutputDoesNotRender) {
  Result r = run("run torus --explain");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(r.out.empty());
  EXPECT_TRUE(files(dir).empty());
}

TEST_F(Cli, StatsPrintsJson) {
  Result r = run("run wall --size 64 --stats");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
}

TEST_F(Cli, SampleSceneFilesRender) {
  for (const char* f : {"scenes/wall-gold.json", "scenes/torus-hardware.json"}) {
    SCOPED_TRACE(f);
    Result r = run("run " + quote(data(f)) + " --size 40 -o " + quote(path("s.png")));
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(tex::read_image(path("s.png")).width, 40);
  }
}

TEST_F(Cli, RenderAllWritesEveryScene) {
  Result r = run("render-all --size 32 -o " + quote(path("all")));
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string index = slurp(dir / "all" / "index.html");
  for (const auto& name : cgprog::builtin_scene_names()) {
    EXPECT_TRUE(fs::exists(dir / "all" / (name + ".png"))) << name;
    EXPECT_NE(index.find("href=\"" + name + ".png\""), std::string::npos) << name;
  }
  EXPECT_NE(r.out.find("index.html"), std::string::npos);
  Result alias = run("run all --size 16 -o " + quote(path("all2")));
  ASSERT_EQ(alias.rc, 0) << alias.err;
  EXPECT_TRUE(fs::exists(dir / "all2" / "index.html"));
}

TEST_F(Cli, HelpMentionsExitCodes) {
  Result r = run("--help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("Exit codes"), std::string::npos);
  EXPECT_EQ(run("run --help").rc, 0);
}

/// Starts cgpipe ARGS with SIGINT at its default disposition and unblocked (whatever the test
/// runner's), stdout and stderr to /dev/null; the pid, or -1.
pid_t spawn_cgpipe(const std::vector<std::string>& cgpipe_args) {
  std::vector<std::string> args{CGPIPE_BIN};
  args.insert(args.end(), cgpipe_args.begin(), cgpipe_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  posix_spawnattr_setsigdefault(&attr, &def);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, CGPIPE_BIN, &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

TEST_F(Cli, SigintStopsASequenceAfterTheCurrentFrame) {
  fs::create_directories(dir / "seq");
  const std::string out = path("seq/f.png");
  // An output of an earlier run that this one would overwrite had it not been interrupted.
  const fs::path old_frame = dir / "seq" / "f_90000.png";
  std::ofstream(old_frame) << "an earlier run's frame";
  const pid_t pid = spawn_cgpipe({"run", "torus", "--size", "64", "--threads", "0", "--frames", "0:100000", "-q", "-o", out});
  ASSERT_GT(pid, 0);
  auto count = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir / "seq"))
      if (e.path().extension() == ".png" && e.path().filename().string()[0] == 'f') ++n;
    return n;
  };
  auto t0 = std::chrono::steady_clock::now();
  while (count() < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  // The earlier file is untouched; finished frames are kept, numbered from 0 without gaps,
  // readable, and no temporary is left.
  EXPECT_EQ(slurp(old_frame), "an earlier run's frame");
  fs::remove(old_frame);
  auto names = files(dir / "seq");
  ASSERT_GE(names.size(), 3u);
  for (size_t i = 0; i < names.size(); ++i) {
    char expected[32];
    std::snprintf(expected, sizeof expected, "f_%04zu.png", i);
    EXPECT_EQ(names[i], expected);
  }
  EXPECT_EQ(tex::read_image((dir / "seq" / names.back()).string()).width, 64);
}

// A second Ctrl-C ends the program at once, even in the middle of writing a frame: the files
// being written are removed first, so no temporary is left and earlier files stay as they were.
TEST_F(Cli, SecondSigintEndsAtOnceLeavingNoTemporaries) {
  fs::create_directories(dir / "seq");
  const fs::path old_frame = dir / "seq" / "f_90000.exr";
  std::ofstream(old_frame) << "an earlier run's frame";
  // Large float frames with a dump: most of each frame's time is spent writing files.
  const pid_t pid = spawn_cgpipe({"run", "wall", "--size", "1024", "--frames", "0:100000", "-q", "--dump",
                                  "depth,lightDir,light,normal", "-o", path("seq/f.exr")});
  ASSERT_GT(pid, 0);
  auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(dir / "seq" / "f_0000.exr") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGINT);  // may find it already gone
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const bool by_sigint = WIFSIGNALED(status) && WTERMSIG(status) == SIGINT;
  const bool stopped = WIFEXITED(status) && WEXITSTATUS(status) == 130;
  EXPECT_TRUE(by_sigint || stopped) << "status " << status;
  EXPECT_EQ(slurp(old_frame), "an earlier run's frame");
  for (const auto& name : files(dir / "seq")) {
    SCOPED_TRACE(name);
    EXPECT_NE(name[0], '.') << "a temporary file was left";
    EXPECT_TRUE(name.size() > 4 && name[0] == 'f' && name.substr(name.size() - 4) == ".exr");  // f_N.exr, f.dump_N.exr
  }
}

}  // namespace

// `cgpipe profile` estimates a scene's memory before it allocates and refuses above --max-memory
// (an input error, nothing written); a malformed size is a usage error.
TEST_F(Cli, ProfileRefusesAboveTheMemoryLimit) {
  const std::string out = path("prof");
  Result r = run("profile wall --size 4096 --max-memory 64M -o " + quote(out));
  expect_error(r, 3, "memory limit of 64.0 MiB");
  EXPECT_FALSE(fs::exists(fs::path(out) / "index.html"));
  expect_error(run("profile wall --max-memory lots -o " + quote(out)), 2, "--max-memory");
}
