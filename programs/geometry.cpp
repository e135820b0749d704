// Scene geometry: see geometry.h.
#include "programs/geometry.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace cgprog {
namespace {

using dvec3 = std::array<double, 3>;

dvec3 to_d(const vec3& v) { return {v[0], v[1], v[2]}; }
dvec3 sub(const dvec3& a, const dvec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
dvec3 add(const dvec3& a, const dvec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
dvec3 scale(const dvec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const dvec3& a, const dvec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
dvec3 cross(const dvec3& a, const dvec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double len(const dvec3& a) { return std::sqrt(dot(a, a)); }
vec3 to_f(const dvec3& v) { return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])}; }

/// Quad (a, b, c, d) -> (a, b, c), (a, c, d).
void push_quad(std::vector<uint32_t>& idx, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  idx.insert(idx.end(), {a, b, c, a, c, d});
}

/// Area-weighted vertex normals (unnormalized cross products summed), normalized.
std::vector<vec3> area_normals(const std::vector<vec3>& pos, const std::vector<uint32_t>& idx) {
  std::vector<dvec3> sum(pos.size(), dvec3{0, 0, 0});
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    dvec3 p0 = to_d(pos[idx[t]]), p1 = to_d(pos[idx[t + 1]]), p2 = to_d(pos[idx[t + 2]]);
    dvec3 n = cross(sub(p1, p0), sub(p2, p0));
    for (int c = 0; c < 3; ++c) sum[idx[t + c]] = add(sum[idx[t + c]], n);
  }
  std::vector<vec3> out(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    double l = len(sum[i]);
    out[i] = l > 0 ? to_f(scale(sum[i], 1.0 / l)) : vec3{0, 0, 1};
  }
  return out;
}

/// Any unit vector perpendicular to n: Gram-Schmidt of the axis where n is smallest.
dvec3 perpendicular(const dvec3& n) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(n[i]) < std::fabs(n[k])) k = i;
  dvec3 axis{0, 0, 0};
  axis[k] = 1;
  dvec3 t = sub(axis, scale(n, dot(n, axis)));
  double l = len(t);
  return l > 0 ? scale(t, 1.0 / l) : dvec3{1, 0, 0};
}

}  // namespace

Mesh make_wall() {
  Mesh m;
  m.positions = {{-7, -7, 0}, {7, -7, 0}, {7, 7, 0}, {-7, 7, 0}};
  m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.normals.assign(4, vec3{0, 0, 1});
  m.tangents.assign(4, vec3{1, 0, 0});
  push_quad(m.indices, 0, 1, 2, 3);
  return m;
}

Mesh make_room() {
  struct Face {
    vec3 normal, tangent;
    std::array<vec3, 4> p;
    std::array<vec2, 4> uv;
  };
  // spec §2.3 table, in the order the port draws them
  const Face faces[6] = {
      {{0, 0, 1}, {1, 0, 0}, {{{-7, -7, 0}, {7, -7, 0}, {7, 7, 0}, {-7, 7, 0}}}, {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}},
      {{0, 1, 0}, {1, 0, 0}, {{{-7, -7, 14}, {7, -7, 14}, {7, -7, 0}, {-7, -7, 0}}}, {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}},
      {{0, -1, 0}, {1, 0, 0}, {{{-7, 7, 0}, {7, 7, 0}, {7, 7, 14}, {-7, 7, 14}}}, {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}},
      {{1, 0, 0}, {0, 0, -1}, {{{-7, -7, 0}, {-7, 7, 0}, {-7, 7, 14}, {-7, -7, 14}}}, {{{1, 0}, {1, 1}, {0, 1}, {0, 0}}}},
      {{-1, 0, 0}, {0, 0, 1}, {{{7, -7, 0}, {7, -7, 14}, {7, 7, 14}, {7, 7, 0}}}, {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}},
      {{0, 0, -1}, {1, 0, 0}, {{{-7, -7, 14}, {-7, 7, 14}, {7, 7, 14}, {7, -7, 14}}}, {{{0, 1}, {0, 0}, {1, 0}, {1, 1}}}},
  };
  Mesh m;
  for (const Face& f : faces) {
    auto base = static_cast<uint32_t>(m.positions.size());
    for (int k = 0; k < 4; ++k) {
      m.positions.push_back(f.p[k]);
      m.texcoords.push_back(f.uv[k]);
      m.normals.push_back(f.normal);
      m.tangents.push_back(f.tangent);
    }
    push_quad(m.indices, base, base + 1, base + 2, base + 3);
  }
  return m;
}

Mesh make_torus_patch(int rings, int sides, float ring_radius, float tube_radius) {
  Mesh m;
  // Every array at its final size up front: a dense torus (millions of vertices) is not copied
  // while it grows.
  const size_t nv = (2 * static_cast<size_t>(sides) + 4) * static_cast<size_t>(rings);
  m.parametric.reserve(nv), m.texcoords.reserve(nv), m.positions.reserve(nv), m.normals.reserve(nv);
  m.tangents.reserve(nv);
  m.indices.reserve(6 * (static_cast<size_t>(sides) + 1) * static_cast<size_t>(rings));
  const float cm = 1.0f / static_cast<float>(rings);  // m = 1.0f/columns
  const float rn = 1.0f / static_cast<float>(sides);  // n = 1.0f/rows
  const double pi2 = 6.28318530;
  auto emit = [&](float s, float t) {
    m.parametric.push_back({s, t});
    m.texcoords.push_back({-6.0f * s, 2.0f * t});
    double th = pi2 * s, ph = pi2 * t;
    double r = ring_radius + tube_radius * std::cos(ph);
    m.positions.push_back(to_f({r * std::cos(th), r * std::sin(th), tube_radius * std::sin(ph)}));
    m.normals.push_back(to_f({std::cos(th) * std::cos(ph), std::sin(th) * std::cos(ph), std::sin(ph)}));
    m.tangents.push_back(to_f({-std::sin(th), std::cos(th), 0.0}));
  };
  for (int i = 0; i < rings; ++i) {
    auto base = static_cast<uint32_t>(m.parametric.size());
    for (int j = 0; j <= sides; ++j) {
      emit(static_cast<float>(i) * cm, static_cast<float>(j) * rn);
      emit(static_cast<float>(i + 1) * cm, static_cast<float>(j) * rn);
    }
    emit(static_cast<float>(i) * cm, 0.0f);
    emit(static_cast<float>(i + 1) * cm, 0.0f);
    for (int k = 0; k <= sides; ++k) {  // sides + 1 quads per strip, the last one of zero area
      uint32_t v = base + 2 * static_cast<uint32_t>(k);
      push_quad(m.indices, v, v + 1, v + 3, v + 2);
    }
  }
  return m;
}

Mesh make_uv_sphere(float radius, int slices, int stacks, float u_repeat, float v_repeat) {
  Mesh m;
  const size_t nv = (static_cast<size_t>(stacks) + 1) * (static_cast<size_t>(slices) + 1);
  m.positions.reserve(nv), m.normals.reserve(nv), m.texcoords.reserve(nv);
  m.indices.reserve(6 * static_cast<size_t>(slices) * static_cast<size_t>(stacks));
  const double pi = 3.14159265358979323846;
  for (int j = 0; j <= stacks; ++j) {
    double lat = -pi / 2 + pi * j / stacks;
    for (int i = 0; i <= slices; ++i) {
      double th = 2 * pi * i / slices;
      dvec3 n{std::cos(lat) * std::sin(th), std::sin(lat), std::cos(lat) * std::cos(th)};
      if (j == 0 || j == stacks) n = {0, j == 0 ? -1.0 : 1.0, 0};
      m.positions.push_back(to_f(scale(n, radius)));
      m.normals.push_back(to_f(n));
      m.texcoords.push_back({u_repeat * static_cast<float>(i) / static_cast<float>(slices),
                             v_repeat * static_cast<float>(j) / static_cast<float>(stacks)});
    }
  }
  auto at = [&](int i, int j) { return static_cast<uint32_t>(j * (slices + 1) + i); };
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (j != 0) m.indices.insert(m.indices.end(), {a, b, c});           // (a, b) meet at the south pole
      if (j != stacks - 1) m.indices.insert(m.indices.end(), {a, c, d});  // (c, d) meet at the north pole
    }
  return m;
}

TangentReport compute_tangents(Mesh& m) {
  TangentReport rep;
  const size_t n0 = m.positions.size();
  if (m.normals.size() != n0) m.normals = area_normals(m.positions, m.indices);
  if (m.texcoords.size() != n0) m.texcoords.assign(n0, vec2{0, 0});

  std::vector<dvec3> tsum(n0, dvec3{0, 0, 0});
  std::vector<int> sign(n0, 0);                         // handedness of the first contribution
  std::vector<uint32_t> twin(n0, UINT32_MAX);           // split copy for the other handedness
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const uint32_t i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
    dvec3 e1 = sub(to_d(m.positions[i1]), to_d(m.positions[i0]));
    dvec3 e2 = sub(to_d(m.positions[i2]), to_d(m.positions[i0]));
    double ds1 = double(m.texcoords[i1][0]) - m.texcoords[i0][0], dt1 = double(m.texcoords[i1][1]) - m.texcoords[i0][1];
    double ds2 = double(m.texcoords[i2][0]) - m.texcoords[i0][0], dt2 = double(m.texcoords[i2][1]) - m.texcoords[i0][1];
    double det = ds1 * dt2 - ds2 * dt1;
    if (det == 0.0 || !std::isfinite(det)) {
      ++rep.degenerate_uv_triangles;
      continue;
    }
    dvec3 T = scale(sub(scale(e1, dt2), scale(e2, dt1)), 1.0 / det);
    dvec3 B = scale(sub(scale(e2, ds1), scale(e1, ds2)), 1.0 / det);
    for (int c = 0; c < 3; ++c) {
      uint32_t v = m.indices[t + c];
      int s = dot(cross(to_d(m.normals[v]), T), B) >= 0 ? 1 : -1;
      if (sign[v] == 0) sign[v] = s;
      if (s != sign[v]) {  // mirrored: this corner goes to the vertex's twin
        if (twin[v] == UINT32_MAX) {
          twin[v] = static_cast<uint32_t>(m.positions.size());
          m.positions.push_back(m.positions[v]);
          m.normals.push_back(m.normals[v]);
          m.texcoords.push_back(m.texcoords[v]);
          if (!m.parametric.empty()) m.parametric.push_back(m.parametric[v]);
          tsum.push_back({0, 0, 0});
          ++rep.split_vertices;
        }
        m.indices[t + c] = twin[v];
        v = twin[v];
      }
      tsum[v] = add(tsum[v], T);
    }
  }
  m.tangents.resize(m.positions.size());
  for (size_t v = 0; v < m.positions.size(); ++v) {
    dvec3 n = to_d(m.normals[v]);
    // Gram-Schmidt against the unit N: a float normal is unit only to ~2^-24, and when T is nearly
    // parallel to N the residual (1 - |N|²)·T would dominate what is left of it.
    const double nl = len(n);
    if (nl > 0) n = scale(n, 1.0 / nl);
    dvec3 t = sub(tsum[v], scale(n, dot(n, tsum[v])));
    double l = len(t);
    // Relative threshold only: tiny meshes (positions ~1e-30) have tiny tangents, not missing ones.
    if (!(l > 1e-12 * len(tsum[v]))) {
      t = perpendicular(n);
      ++rep.fallback_vertices;
    } else {
      t = scale(t, 1.0 / l);
    }
    m.tangents[v] = to_f(t);
  }
  return rep;
}

// ---- OBJ ------------------------------------------------------------------------------------
namespace {

/// A token of the file for an error message: at most 40 characters, control bytes as '?'.
std::string excerpt(std::string_view tok) {
  constexpr size_t kMax = 40;
  std::string out;
  for (char ch : tok.substr(0, kMax)) out += (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ? '?' : ch;
  if (tok.size() > kMax) out += "...";
  return out;
}

struct ObjParser {
  const std::string& path;
  const ObjLimits& limits;
  int line_no = 0;

  [[noreturn]] void fail(const std::string& msg) const {
    throw SceneError(path + ":" + std::to_string(line_no) + ": " + msg);
  }
  float number(std::string_view tok, const char* what) const {
    float v = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || p != tok.data() + tok.size() || !std::isfinite(v))
      fail(std::string("bad ") + what + " number '" + excerpt(tok) + "'");
    return v;
  }
  /// OBJ index (1-based, or negative relative to the current count) -> 0-based; count = list size.
  uint32_t index(std::string_view tok, size_t count, const char* what) const {
    long long v = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || p != tok.data() + tok.size()) fail(std::string("bad ") + what + " index '" + excerpt(tok) + "'");
    long long r = v > 0 ? v - 1 : static_cast<long long>(count) + v;
    if (v == 0 || r < 0 || r >= static_cast<long long>(count))
      fail(std::string(what) + " index " + std::to_string(v) + " out of range (" + std::to_string(count) + " defined)");
    return static_cast<uint32_t>(r);
  }
};

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

Mesh read_obj(const std::string& path, const ObjLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open OBJ file: " + std::strerror(errno));
  ObjParser P{path, limits};
  std::vector<vec3> v, vn;
  std::vector<vec2> vt;
  struct Corner { uint32_t v, vt, vn; };  // vt/vn = UINT32_MAX when absent
  std::vector<std::array<Corner, 3>> tris;
  size_t faces = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++P.line_no;
    if (line.size() > limits.max_line_length) P.fail("line longer than " + std::to_string(limits.max_line_length) + " characters");
    std::string_view s(line);
    if (auto h = s.find('#'); h != std::string_view::npos) s = s.substr(0, h);
    auto tok = split_ws(s);
    if (tok.empty()) continue;
    const std::string_view k = tok[0];
    auto check_count = [&](size_t n, const char* what) {
      if (n >= limits.max_elements) P.fail(std::string("more than ") + std::to_string(limits.max_elements) + " " + what);
    };
    if (k == "v") {
      if (tok.size() < 4 || tok.size() > 5) P.fail("'v' needs 3 coordinates (x y z [w])");
      check_count(v.size(), "vertices");
      v.push_back({P.number(tok[1], "v"), P.number(tok[2], "v"), P.number(tok[3], "v")});
      if (tok.size() == 5 && P.number(tok[4], "v") != 1.0f) P.fail("'v' with w != 1 is not supported");
    } else if (k == "vt") {
      if (tok.size() < 2 || tok.size() > 4) P.fail("'vt' needs 1 to 3 coordinates (u [v [w]])");
      check_count(vt.size(), "texture coordinates");
      vt.push_back({P.number(tok[1], "vt"), tok.size() > 2 ? P.number(tok[2], "vt") : 0.0f});
      if (tok.size() > 3) (void)P.number(tok[3], "vt");
    } else if (k == "vn") {
      if (tok.size() != 4) P.fail("'vn' needs 3 components");
      check_count(vn.size(), "normals");
      vn.push_back({P.number(tok[1], "vn"), P.number(tok[2], "vn"), P.number(tok[3], "vn")});
    } else if (k == "f") {
      if (tok.size() < 4) P.fail("'f' needs at least 3 vertices");
      if (tok.size() - 1 > limits.max_face_vertices) P.fail("face with more than " + std::to_string(limits.max_face_vertices) + " vertices");
      check_count(faces++, "faces");
      std::vector<Corner> poly;
      for (size_t i = 1; i < tok.size(); ++i) {
        std::string_view c = tok[i];
        size_t s1 = c.find('/');
        Corner cr{0, UINT32_MAX, UINT32_MAX};
        cr.v = P.index(c.substr(0, s1), v.size(), "vertex");
        if (s1 != std::string_view::npos) {
          std::string_view rest = c.substr(s1 + 1);
          size_t s2 = rest.find('/');
          std::string_view a = rest.substr(0, s2);
          if (!a.empty()) cr.vt = P.index(a, vt.size(), "texture coordinate");
          if (s2 != std::string_view::npos) {
            std::string_view b = rest.substr(s2 + 1);
            if (b.empty() || b.find('/') != std::string_view::npos) P.fail("bad face vertex '" + excerpt(c) + "'");
            cr.vn = P.index(b, vn.size(), "normal");
          }
        }
        poly.push_back(cr);
      }
      if (tris.size() + (poly.size() - 2) > limits.max_elements)
        P.fail("more than " + std::to_string(limits.max_elements) + " triangles");
      for (size_t i = 1; i + 1 < poly.size(); ++i) tris.push_back({poly[0], poly[i], poly[i + 1]});
    } else if (k == "o" || k == "g" || k == "s" || k == "usemtl" || k == "mtllib" || k == "l" || k == "p" ||
               k == "vp") {
      continue;
    } else {
      P.fail("unknown statement '" + excerpt(k) + "'");
    }
  }
  if (in.bad()) throw SceneError(path + ": read error");
  if (tris.empty()) throw SceneError(path + ": no faces");

  // Smooth normals per position index, for corners without vn.
  std::vector<uint32_t> pos_idx;
  pos_idx.reserve(tris.size() * 3);
  for (auto& t : tris)
    for (auto& c : t) pos_idx.push_back(c.v);
  std::vector<vec3> smooth = area_normals(v, pos_idx);

  Mesh m;
  struct Key {
    uint32_t v, vt, vn;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return std::hash<uint64_t>()((uint64_t(k.v) << 32) ^ (uint64_t(k.vt) << 16) ^ k.vn);
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> map;
  for (auto& t : tris)
    for (auto& c : t) {
      Key key{c.v, c.vt, c.vn};
      auto [it, fresh] = map.try_emplace(key, static_cast<uint32_t>(m.positions.size()));
      if (fresh) {
        m.positions.push_back(v[c.v]);
        m.texcoords.push_back(c.vt == UINT32_MAX ? vec2{0, 0} : vt[c.vt]);
        vec3 n = smooth[c.v];
        if (c.vn != UINT32_MAX) {
          dvec3 d = to_d(vn[c.vn]);
          double l = len(d);
          if (l > 0) n = to_f(scale(d, 1.0 / l));
        }
        m.normals.push_back(n);
      }
      m.indices.push_back(it->second);
    }
  compute_tangents(m);
  return m;
}

void fit_mesh(Mesh& m, float radius) {
  if (m.positions.empty()) return;
  dvec3 lo = to_d(m.positions[0]), hi = lo;
  for (auto& p : m.positions)
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], double(p[i]));
      hi[i] = std::max(hi[i], double(p[i]));
    }
  dvec3 c = scale(add(lo, hi), 0.5);
  double r = 0;
  for (auto& p : m.positions) r = std::max(r, len(sub(to_d(p), c)));
  double s = r > 0 ? radius / r : 1.0;
  for (auto& p : m.positions) p = to_f(scale(sub(to_d(p), c), s));
}

Mesh load_geometry(const Geometry& g) {
  if (g.shape == "wall") return make_wall();
  if (g.shape == "room") return make_room();
  if (g.shape == "torus") return make_torus_patch(g.rings, g.sides, g.ring_radius, g.tube_radius);
  if (g.shape == "sphere") {
    // bricks kept square: 4 repeats around, 2 from pole to pole
    Mesh m = make_uv_sphere(g.sphere_radius, g.rings, g.sides, 4.0f, 2.0f);
    compute_tangents(m);
    return m;
  }
  if (g.shape == "obj") {
    Mesh m = read_obj(g.obj_path);
    if (g.obj_fit_radius > 0) fit_mesh(m, g.obj_fit_radius);
    return m;
  }
  throw SceneError("geometry.shape must be wall, room, torus, sphere or obj, got '" + g.shape + "'");
}

}  // namespace cgprog
