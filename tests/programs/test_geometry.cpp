// Geometry: the Toolkit's meshes, the UV sphere, the OBJ reader and the §8.4 tangents.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "programs/geometry.h"

using namespace cgprog;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  auto p = std::filesystem::temp_directory_path() / ("cgpipe_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

double signed_area_z(const Mesh& m, size_t t) {
  const vec3 &a = m.positions[m.indices[3 * t]], &b = m.positions[m.indices[3 * t + 1]],
             &c = m.positions[m.indices[3 * t + 2]];
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
}

std::string error_of(const std::string& path) {
  try {
    read_obj(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Geometry, WallIsOneCounterClockwiseQuad) {
  Mesh m = make_wall();
  ASSERT_EQ(m.vertex_count(), 4u);
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_GT(signed_area_z(m, 0), 0);  // CCW seen from +z
  EXPECT_GT(signed_area_z(m, 1), 0);
  EXPECT_DOUBLE_EQ(signed_area_z(m, 0) + signed_area_z(m, 1), 14.0 * 14.0);
  // split (a,b,c), (a,c,d)
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(Geometry, RoomFacesAreCounterClockwiseFromInside) {
  Mesh m = make_room();
  ASSERT_EQ(m.triangle_count(), 12u);
  const double inside[3] = {0, 0, 7};
  for (size_t t = 0; t < 12; ++t) {
    const vec3 &a = m.positions[m.indices[3 * t]], &b = m.positions[m.indices[3 * t + 1]],
               &c = m.positions[m.indices[3 * t + 2]];
    double e1[3], e2[3], n[3], toward[3];
    for (int i = 0; i < 3; ++i) e1[i] = b[i] - a[i], e2[i] = c[i] - a[i], toward[i] = inside[i] - a[i];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    EXPECT_GT(n[0] * toward[0] + n[1] * toward[1] + n[2] * toward[2], 0) << "triangle " << t;
    // the declared normal agrees with the winding
    const vec3& N = m.normals[m.indices[3 * t]];
    EXPECT_GT(n[0] * N[0] + n[1] * N[1] + n[2] * N[2], 0) << "triangle " << t;
  }
}

TEST(Geometry, TorusPatchCounts) {  // spec §6.7 and §2.4
  Mesh m = make_torus_patch(40, 20, 6, 2);
  EXPECT_EQ(m.parametric.size(), 1760u);
  EXPECT_EQ(m.triangle_count(), 40u * 21u * 2u);
  // strip 0: the closing pair returns to t = 0
  EXPECT_EQ(m.parametric[42][1], 0.0f);
  EXPECT_EQ(m.parametric[43][0], 1.0f / 40.0f);
  // the 21st quad of each strip has zero area: its t = 1 and t = 0 rows share positions
  size_t zero = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const vec3 &a = m.positions[m.indices[3 * t]], &b = m.positions[m.indices[3 * t + 1]],
               &c = m.positions[m.indices[3 * t + 2]];
    double e1[3], e2[3];
    for (int i = 0; i < 3; ++i) e1[i] = b[i] - a[i], e2[i] = c[i] - a[i];
    double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2], cz = e1[0] * e2[1] - e1[1] * e2[0];
    if (std::sqrt(cx * cx + cy * cy + cz * cz) < 1e-4) ++zero;
  }
  EXPECT_EQ(zero, 80u);  // 40 strips x 2 triangles: 800 visible quads remain
  // quad k of a strip is (v2k, v2k+1, v2k+3, v2k+2) split (a,b,c), (a,c,d)
  EXPECT_EQ(m.indices[0], 0u);
  EXPECT_EQ(m.indices[1], 1u);
  EXPECT_EQ(m.indices[2], 3u);
  EXPECT_EQ(m.indices[5], 2u);
}

TEST(Tangents, FlatQuadGetsPlusS) {
  Mesh m = make_wall();
  m.tangents.clear();
  auto rep = compute_tangents(m);
  EXPECT_EQ(rep.degenerate_uv_triangles, 0u);
  EXPECT_EQ(rep.split_vertices, 0u);
  for (auto& t : m.tangents) {
    EXPECT_NEAR(t[0], 1, 1e-6);
    EXPECT_NEAR(t[1], 0, 1e-6);
  }
}

TEST(Tangents, SphereTangentsAreUnitAndPerpendicular) {
  Mesh m = make_uv_sphere(2.0f, 16, 8, 1.0f, 1.0f);
  compute_tangents(m);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const vec3 &t = m.tangents[v], &n = m.normals[v];
    EXPECT_NEAR(t[0] * t[0] + t[1] * t[1] + t[2] * t[2], 1.0, 1e-5);
    EXPECT_NEAR(t[0] * n[0] + t[1] * n[1] + t[2] * n[2], 0.0, 1e-5);
  }
  // at the front (theta = 0, equator) T points along +x (increasing u)
  size_t front = 4 * 17 + 0;  // stack 4 of 8 = equator, slice 0
  EXPECT_NEAR(m.positions[front][2], 2.0, 1e-5);
  EXPECT_NEAR(m.tangents[front][0], 1.0, 1e-3);
}

TEST(Tangents, DegenerateUVsFallBackToAPerpendicular) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals.assign(3, vec3{0, 0, 1});
  m.texcoords.assign(3, vec2{0.5f, 0.5f});  // repeated: det = 0
  m.indices = {0, 1, 2};
  auto rep = compute_tangents(m);
  EXPECT_EQ(rep.degenerate_uv_triangles, 1u);
  EXPECT_EQ(rep.fallback_vertices, 3u);
  for (auto& t : m.tangents) EXPECT_NEAR(t[2], 0.0, 1e-6);  // perpendicular to N = z
}

TEST(Tangents, MirroredUVsSplitTheSharedVertices) {
  // two triangles sharing edge (1,2); the second has its u mirrored
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}};
  m.normals.assign(4, vec3{0, 0, 1});
  m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 0}};  // vertex 3 at u = 0 again: mirrored about x = 1
  m.indices = {0, 1, 2, 1, 3, 2};
  auto rep = compute_tangents(m);
  EXPECT_EQ(rep.split_vertices, 2u);  // vertices 1 and 2 are shared by both handednesses
  EXPECT_EQ(m.vertex_count(), 6u);
  EXPECT_NEAR(m.tangents[0][0], 1.0, 1e-6);    // first triangle: +x
  EXPECT_NEAR(m.tangents[3][0], -1.0, 1e-6);   // mirrored one: -x
  EXPECT_NEAR(m.tangents[m.indices[3]][0], -1.0, 1e-6);
}

TEST(Obj, ReadsPolygonsNegativeIndicesAndNormals) {
  auto p = write_temp("quad.obj",
                      "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 2\n"
                      "g quad\ns off\nf -4/-4/1 -3/-3/1 -2/-2/1 -1/-1/1\n");
  Mesh m = read_obj(p);
  EXPECT_EQ(m.triangle_count(), 2u);  // fan-split
  EXPECT_EQ(m.vertex_count(), 4u);
  EXPECT_FLOAT_EQ(m.normals[0][2], 1.0f);  // normalized
  EXPECT_NEAR(m.tangents[0][0], 1.0, 1e-6);
}

TEST(Obj, ComputesNormalsWhenMissing) {
  auto p = write_temp("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  Mesh m = read_obj(p);
  EXPECT_FLOAT_EQ(m.normals[0][2], 1.0f);
}

TEST(Obj, ErrorsNameTheFileAndLine) {
  EXPECT_NE(error_of("/nonexistent/x.obj").find("/nonexistent/x.obj"), std::string::npos);
  auto bad_index = write_temp("bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  EXPECT_NE(error_of(bad_index).find(bad_index + ":4:"), std::string::npos) << error_of(bad_index);
  EXPECT_NE(error_of(bad_index).find("out of range"), std::string::npos);
  auto garbage = write_temp("garbage.obj", "v 0 0 0\nhello world\n");
  EXPECT_NE(error_of(garbage).find(garbage + ":2:"), std::string::npos) << error_of(garbage);
  auto bad_num = write_temp("bad_num.obj", "v 0 nan 0\n");
  EXPECT_NE(error_of(bad_num).find(":1:"), std::string::npos);
  auto zero = write_temp("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  EXPECT_NE(error_of(zero).find(":4:"), std::string::npos);
  auto empty = write_temp("empty.obj", "v 0 0 0\n");
  EXPECT_NE(error_of(empty).find("no faces"), std::string::npos);
}

TEST(Obj, LimitsAreEnforced) {
  auto p = write_temp("many.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n");
  ObjLimits lim;
  lim.max_elements = 3;
  try {
    read_obj(p, lim);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(":4:"), std::string::npos) << e.what();
  }
}

// One polygon of many corners is many triangles: the triangle count is limited too, before the
// list grows (a 1000-corner face in a file of 10 faces would otherwise make 10 000 triangles).
TEST(Obj, TriangleCountIsLimitedAfterFanSplitting) {
  // 4 vertices, one face of 12 corners (its corners repeat): 10 triangles.
  auto p = write_temp("fan.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4 1 2 3 4 1 2 3 4\n");
  ObjLimits lim;
  lim.max_elements = 10;
  EXPECT_EQ(read_obj(p, lim).triangle_count(), 10u);
  lim.max_elements = 9;
  try {
    read_obj(p, lim);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(":5: more than 9 triangles"), std::string::npos) << e.what();
  }
}

// Found by the bad-input corpus (tests/programs/data/bad-files/mesh_binary.obj): the token a
// message quotes is the file's bytes; control characters are shown as '?' and long tokens cut, so
// the error stays one short, printable line.
TEST(Obj, ErrorsQuoteTokensPrintably) {
  std::string junk = "\x01\x02\x1b[2J";
  junk += std::string(100, 'x');
  auto p = write_temp("junk.obj", "v 0 0 0\n" + junk + " 1 2\n");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":2: unknown statement '???[2J" + std::string(34, 'x') + "...'"), std::string::npos) << e;
  for (char c : e) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f) << int(c);
  auto bad_number = write_temp("junk_number.obj", "v 0 1\x7f 0\n");
  EXPECT_NE(error_of(bad_number).find(":1: bad v number '1?'"), std::string::npos) << error_of(bad_number);
}
