// Internal to the stability catalogue (programs/stability*.cpp): a case definition is the case
// with its expectation already written, plus the function that measures it. The groups' builders
// only append definitions; nothing is measured until run_stability() has the whole list.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "programs/stability.h"

namespace cgprog::stability {

struct CaseDef {
  StabilityCase c;                       ///< name, group, input, method, expectation (no measurement yet)
  std::function<Measurement()> measure;  ///< runs the real code path
};
using Catalogue = std::vector<CaseDef>;

/// A case named "GROUP/LABEL/WHAT" in GROUP, with its input and method; expect and measure to fill.
inline CaseDef new_case(const std::string& group, const std::string& label, const std::string& what,
                        std::string input, std::string method) {
  CaseDef d;
  d.c.name = group + "/" + label + "/" + what;
  d.c.group = group;
  d.c.input = std::move(input);
  d.c.method = std::move(method);
  return d;
}

// One builder per group (stability_vectors.cpp, stability_surface.cpp, stability_raster.cpp).
void add_vector_cases(Catalogue&);       ///< "vectors": math normalizations, texCUBE stand-ins, the cube map
void add_cube_cases(Catalogue&);         ///< "cube": face selection ties, the documented rule
void add_heightfield_cases(Catalogue&);  ///< "heightfield": height field -> normal map
void add_tangent_cases(Catalogue&);      ///< "tangent": §8.4 tangent frames
void add_lighting_cases(Catalogue&);     ///< "lighting": self-shadowing programs, pow, saturate
void add_raster_cases(Catalogue&);       ///< "raster": clipping, setup, interpolation through cgp::Pipeline

// Shared helpers (stability.cpp).
/// Shortest round-trip spelling of a float ("1e-40", "3.4028235e+38", "nan", "-inf").
std::string num(double v);
/// "(x, y, z)" with num().
std::string vec(double x, double y, double z);
/// Angle in degrees between a float result and a double reference direction (atan2 form, so
/// accurate for tiny angles; both scaled first so no product overflows). NaN if either is zero or
/// not finite.
double angle_deg(const double (&a)[3], const double (&b)[3]);
/// All finite.
inline bool finite3(const double (&a)[3]) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

inline Expectation accurate(double bound, std::string unit, std::string text) {
  return {Expect::Accurate, bound, std::move(unit), std::move(text)};
}
inline Expectation documented(std::string text, std::string unit = "deg") {
  return {Expect::Documented, 0.0, std::move(unit), std::move(text)};
}
inline Expectation robust(std::string text, std::string unit = "") {
  return {Expect::Robust, 0.0, std::move(unit), std::move(text)};
}

}  // namespace cgprog::stability
