// `cgpipe stability`: the catalogue runner, the report formats and the command. The cases
// themselves are in stability_vectors.cpp (vectors, cube), stability_surface.cpp (heightfield,
// tangent, lighting) and stability_raster.cpp (raster). See programs/stability.h.
#include "programs/stability.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "programs/output.h"
#include "programs/stability_internal.h"

namespace cgprog {

namespace fs = std::filesystem;

namespace stability {

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Shortest spelling that reads back to the same float when v is a float, else to the double.
  const float f = static_cast<float>(v);
  char b[64];
  std::to_chars_result r = static_cast<double>(f) == v ? std::to_chars(b, b + sizeof b, f)
                                                       : std::to_chars(b, b + sizeof b, v, std::chars_format::general, 6);
  return std::string(b, r.ptr);
}

std::string vec(double x, double y, double z) { return "(" + num(x) + ", " + num(y) + ", " + num(z) + ")"; }

double angle_deg(const double (&a)[3], const double (&b)[3]) {
  if (!finite3(a) || !finite3(b)) return NAN;
  // Scale each by its largest component so neither the cross nor the dot product overflows.
  const double sa = std::max({std::fabs(a[0]), std::fabs(a[1]), std::fabs(a[2])});
  const double sb = std::max({std::fabs(b[0]), std::fabs(b[1]), std::fabs(b[2])});
  if (sa == 0 || sb == 0) return NAN;
  const double u[3] = {a[0] / sa, a[1] / sa, a[2] / sa}, v[3] = {b[0] / sb, b[1] / sb, b[2] / sb};
  const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  return std::atan2(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), d) * 57.29577951308232;
}

}  // namespace stability

using stability::Catalogue;

int StabilityReport::passed() const {
  return static_cast<int>(std::count_if(cases.begin(), cases.end(), [](const StabilityCase& c) { return c.pass; }));
}

std::vector<std::string> stability_groups() { return {"vectors", "cube", "heightfield", "tangent", "lighting", "raster"}; }

bool judge(const Expectation& e, const Measurement& m) {
  switch (e.kind) {
    case Expect::Accurate: return m.finite && m.holds && m.error <= e.bound;  // a NaN error fails
    case Expect::Documented: return m.holds;
    case Expect::Robust: return m.finite && m.holds;
  }
  return false;
}

StabilityReport run_stability(const std::vector<std::string>& groups) {
  const auto all = stability_groups();
  std::vector<std::string> run = groups.empty() ? all : groups;
  for (const auto& g : run)
    if (std::find(all.begin(), all.end(), g) == all.end()) {
      std::string list;
      for (const auto& a : all) list += (list.empty() ? "" : ", ") + a;
      throw std::invalid_argument("unknown case group '" + g + "'; groups: " + list);
    }
  const auto t0 = std::chrono::steady_clock::now();
  // 1. The whole catalogue, every expectation written ...
  Catalogue cat;
  for (const auto& g : all) {
    if (std::find(run.begin(), run.end(), g) == run.end()) continue;
    if (g == "vectors") stability::add_vector_cases(cat);
    if (g == "cube") stability::add_cube_cases(cat);
    if (g == "heightfield") stability::add_heightfield_cases(cat);
    if (g == "tangent") stability::add_tangent_cases(cat);
    if (g == "lighting") stability::add_lighting_cases(cat);
    if (g == "raster") stability::add_raster_cases(cat);
  }
  // 2. ... then measured, 3. then judged against what was written.
  StabilityReport rep;
  for (const auto& g : all)
    if (std::find(run.begin(), run.end(), g) != run.end()) rep.groups.push_back(g);
  rep.cases.reserve(cat.size());
  for (auto& d : cat) {
    StabilityCase c = std::move(d.c);
    try {
      c.got = d.measure();
    } catch (const std::exception& e) {  // a throw on a hard input is a failure of that case, not of the run
      c.got = Measurement{};
      c.got.result = "threw";
      c.got.holds = false;
      c.got.note = e.what();
    }
    c.pass = judge(c.expect, c.got);
    rep.cases.push_back(std::move(c));
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

// ---- formats ----------------------------------------------------------------------------------

namespace {

const char* kind_name(Expect k) {
  switch (k) {
    case Expect::Accurate: return "accurate";
    case Expect::Documented: return "documented";
    case Expect::Robust: return "robust";
  }
  return "";
}

std::string error_text(const StabilityCase& c) {
  if (std::isnan(c.got.error)) return "n/a";
  return stability::num(c.got.error) + (c.expect.unit.empty() ? "" : " " + c.expect.unit);
}

std::string bound_text(const StabilityCase& c) {
  if (c.expect.kind != Expect::Accurate) return kind_name(c.expect.kind);
  return "<= " + stability::num(c.expect.bound) + " " + c.expect.unit;
}

std::string md_cell(std::string s) {
  std::string o;
  for (char ch : s) {
    if (ch == '|') o += "\\|";
    else if (ch == '\n') o += ' ';
    else o += ch;
  }
  return o;
}

std::string summary_line(const StabilityReport& r) {
  char t[32];
  std::snprintf(t, sizeof t, "%.2f", r.seconds);
  return std::to_string(r.cases.size()) + " cases, " + std::to_string(r.passed()) + " pass, " +
         std::to_string(r.failed()) + " fail (" + t + " s)";
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

std::string stability_markdown(const StabilityReport& r) {
  std::ostringstream o;
  o << "# cgpipe stability\n\n" << summary_line(r) << ". Expected behaviour is written before measuring; error is "
    << "against a double-precision reference.\n\n";
  o << "| case | group | input | method | result | error | finite | expected | bound | pass |\n"
    << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.cases)
    o << "| " << md_cell(c.name) << " | " << c.group << " | " << md_cell(c.input) << " | " << md_cell(c.method)
      << " | " << md_cell(c.got.result) << " | " << md_cell(error_text(c)) << " | " << (c.got.finite ? "yes" : "no")
      << " | " << md_cell(c.expect.text) << " | " << md_cell(bound_text(c)) << " | "
      << (c.pass ? "pass" : "**FAIL** " + md_cell(c.got.note)) << " |\n";
  return o.str();
}

std::string stability_json(const StabilityReport& r) {
  nlohmann::json j;
  j["summary"] = {{"cases", r.cases.size()}, {"passed", r.passed()}, {"failed", r.failed()},
                  {"groups", r.groups},      {"seconds", r.seconds}};
  j["cases"] = nlohmann::json::array();
  for (const auto& c : r.cases)
    j["cases"].push_back({{"name", c.name},
                          {"group", c.group},
                          {"input", c.input},
                          {"method", c.method},
                          {"expected",
                           {{"kind", kind_name(c.expect.kind)},
                            {"bound", number_or_null(c.expect.bound)},
                            {"unit", c.expect.unit},
                            {"text", c.expect.text}}},
                          {"result", c.got.result},
                          {"error", number_or_null(c.got.error)},
                          {"finite", c.got.finite},
                          {"holds", c.got.holds},
                          {"note", c.got.note},
                          {"pass", c.pass}});
  return j.dump(2) + "\n";
}

std::string stability_html_section(const StabilityReport& r) {
  std::ostringstream h;
  h << "<section id=\"stability\">\n<h2>Numerical stability</h2>\n<p>" << html_escape(summary_line(r))
    << ". Each case's expected behaviour was written before it was measured (<code>cgpipe stability</code>, "
       "programs/stability.h); error is against a double-precision reference.</p>\n"
       "<table class=\"stability\"><tr><th>case</th><th>input</th><th>method</th><th>result</th><th>error</th>"
       "<th>finite</th><th>expected</th><th>bound</th><th>pass</th></tr>\n";
  for (const auto& c : r.cases)
    h << "<tr class=\"" << (c.pass ? "pass" : "fail") << "\"><td class=\"l\">" << html_escape(c.name)
      << "</td><td class=\"l\">" << html_escape(c.input) << "</td><td class=\"l\">" << html_escape(c.method)
      << "</td><td class=\"l\">" << html_escape(c.got.result) << "</td><td>" << html_escape(error_text(c))
      << "</td><td>" << (c.got.finite ? "yes" : "no") << "</td><td class=\"l\">" << html_escape(c.expect.text)
      << "</td><td>" << html_escape(bound_text(c)) << "</td><td>"
      << (c.pass ? "pass" : "<b>FAIL</b> " + html_escape(c.got.note)) << "</td></tr>\n";
  h << "</table>\n</section>\n";
  return h.str();
}

// ---- the command ------------------------------------------------------------------------------

namespace {

struct StabilityArgs {
  std::string cases, json, markdown, out_dir;
  bool quiet = false;
};

std::vector<std::string> split_groups(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void write_staged(OutputSet& set, const std::string& path, const std::string& text) {
  const std::string tmp = set.stage(path);
  std::ofstream f(tmp, std::ios::binary);
  if (!f) throw IoError("cannot write '" + path + "': cannot create a file in its folder");
  f << text;
  f.flush();
  if (!f) throw IoError("cannot write '" + path + "': write failed (disk full?)");
}

int run_stability_command(const StabilityArgs& a) {
  std::vector<std::string> groups = split_groups(a.cases);
  if (!a.cases.empty() && groups.empty()) throw CLI::ValidationError("--cases", "empty group list");
  const auto all = stability_groups();
  for (const auto& g : groups)
    if (std::find(all.begin(), all.end(), g) == all.end()) {
      std::string list;
      for (const auto& x : all) list += (list.empty() ? "" : ", ") + x;
      throw CLI::ValidationError("--cases", "unknown group '" + g + "'; valid values: " + list);
    }
  // Outputs are checked before running, and written all or nothing afterwards.
  if (!a.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    if (!fs::is_directory(a.out_dir)) throw IoError("cannot create output folder '" + a.out_dir + "'");
  }
  std::vector<std::pair<std::string, int>> files;  // path, format (0 md, 1 json, 2 html)
  const bool json_stdout = a.json == "-";  // the JSON on stdout, in place of the table
  if (!a.json.empty() && !json_stdout) files.push_back({a.json, 1});
  if (!a.markdown.empty()) files.push_back({a.markdown, 0});
  if (!a.out_dir.empty()) {
    files.push_back({(fs::path(a.out_dir) / "stability.md").string(), 0});
    files.push_back({(fs::path(a.out_dir) / "stability.json").string(), 1});
    files.push_back({(fs::path(a.out_dir) / "index.html").string(), 2});
  }
  for (const auto& f : files) check_writable_folder_of(f.first);

  const StabilityReport rep = run_stability(groups);
  const std::string md = stability_markdown(rep);
  {
    OutputSet set;
    for (const auto& [path, kind] : files) {
      std::string text;
      if (kind == 0) text = md;
      if (kind == 1) text = stability_json(rep);
      if (kind == 2)
        text = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>cgpipe stability</title>\n"
               "<style>body{font:14px system-ui,sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse}"
               "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#eee}td.l{text-align:left}"
               "tr.fail{background:#fdd}</style></head><body>\n" +
               stability_html_section(rep) + "</body></html>\n";
      write_staged(set, path, text);
    }
    set.commit();
  }
  if (json_stdout) {
    const std::string js = stability_json(rep);
    std::fwrite(js.data(), 1, js.size(), stdout);
  } else if (!a.quiet) {
    std::fwrite(md.data(), 1, md.size(), stdout);
  }
  std::fflush(stdout);
  if (rep.failed() > 0) {
    std::string names;
    int shown = 0;
    for (const auto& c : rep.cases)
      if (!c.pass && shown++ < 5) names += (names.empty() ? "" : ", ") + c.name;
    if (rep.failed() > 5) names += ", …";
    throw CLI::RuntimeError("stability: " + std::to_string(rep.failed()) + " of " + std::to_string(rep.cases.size()) +
                                " cases failed their expectation: " + names,
                            1);
  }
  return 0;
}

}  // namespace

void add_stability_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("stability",
                                 "Numerical stability catalogue: hard cases through the real code paths, each against "
                                 "its written expectation");
  auto a = std::make_shared<StabilityArgs>();
  std::string groups;
  for (const auto& g : stability_groups()) groups += (groups.empty() ? "" : ",") + g;
  cmd->add_option("--cases", a->cases, "Comma-separated case groups (default: all): " + groups);
  cmd->add_option("--json", a->json, "Also write the report as JSON to this file ('-': to stdout, instead of the table)");
  cmd->add_option("--markdown", a->markdown, "Also write the Markdown table to this file");
  cmd->add_option("-o,--output", a->out_dir, "Write DIR/stability.md, DIR/stability.json and DIR/index.html");
  cmd->add_flag("-q,--quiet", a->quiet, "Do not print the Markdown table on stdout");
  cmd->callback([a] { run_stability_command(*a); });
}

}  // namespace cgprog
