// `cgpipe stability` (issue #7): a catalogue of hard numerical cases run through the real code
// paths — math normalizations (textures/normalizers.h), the texture unit's texCUBE stand-ins and a
// real normalization cube map (tex::sampleCube), cube face selection, height field -> normal map,
// §8.4 tangent frames, the self-shadowing fragment programs and the pipeline's clipping, setup and
// interpolation (cgp::Pipeline draws). Each case reports what the method returned, its error
// against a double-precision reference and whether the result stayed finite.
//
// Expectations are data: every case is built with its Expectation (what the code claims to do on
// that input, with a numeric bound) before anything is measured; run_stability() first builds the
// whole catalogue, then measures each case, then judges the measurement against the expectation
// written earlier. A method outside the range where it claims to work gets a "documented"
// expectation: the exact documented behaviour (e.g. Float's dot product overflowing to inf and
// giving (0, 0, 0)), which is checked as strictly as an accuracy claim.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace cgprog {

/// How a case is judged.
enum class Expect : uint8_t {
  Accurate,    ///< finite, every check holds and error <= bound
  Documented,  ///< a documented limitation: the result is exactly the documented one (checks hold); error is
               ///< reported but not bounded
  Robust,      ///< finite and every check holds (counters, faces, no non-finite pixel); no error bound
};

struct Expectation {
  Expect kind = Expect::Accurate;
  double bound = 0.0;  ///< Accurate: largest error allowed, in `unit`
  std::string unit;    ///< "deg", "abs", "rel", "face", …: the unit of error and bound
  std::string text;    ///< the expected behaviour in words (the table's "expected" column)
};

struct Measurement {
  std::string result;                  ///< what came back, printed
  double error = 0.0;                  ///< against the double reference (NaN: no reference applies)
  bool finite = false;                 ///< every value the case produced is finite
  bool holds = true;                   ///< the case's own checks (documented value, counters, face, unit length)
  std::string note;                    ///< why a check failed, or extra figures
};

struct StabilityCase {
  std::string name;    ///< unique, e.g. "vectors/huge-1e30/math:float"
  std::string group;   ///< vectors, cube, heightfield, tangent, lighting, raster
  std::string input;   ///< the input in words/numbers
  std::string method;  ///< the code path measured
  Expectation expect;  ///< fixed before measuring
  Measurement got;
  bool pass = false;
};

struct StabilityReport {
  std::vector<StabilityCase> cases;
  std::vector<std::string> groups;  ///< the groups that were run
  double seconds = 0.0;
  int passed() const;
  int failed() const { return static_cast<int>(cases.size()) - passed(); }
};

/// The catalogue's groups, in order.
std::vector<std::string> stability_groups();
/// Build the catalogue for `groups` (empty: every group), then measure and judge every case.
/// Throws std::invalid_argument naming an unknown group.
StabilityReport run_stability(const std::vector<std::string>& groups = {});
/// Judge one measurement against its expectation (the rule of the Expect kinds above).
bool judge(const Expectation&, const Measurement&);

/// The report as a Markdown table (a summary line, then one row per case).
std::string stability_markdown(const StabilityReport&);
/// The report as JSON: {"summary": {...}, "cases": [{name, group, input, method, expected: {kind,
/// bound, unit, text}, result, error, finite, holds, note, pass}]}; non-finite numbers as null.
std::string stability_json(const StabilityReport&);
/// A self-contained HTML section (<section id="stability">…) for a report page.
std::string stability_html_section(const StabilityReport&);

/// `cgpipe stability [--cases GROUP,…] [--json FILE] [--markdown FILE] [-o DIR] [-q]` (programs/CLI.md).
void add_stability_command(CLI::App& app);

}  // namespace cgprog
