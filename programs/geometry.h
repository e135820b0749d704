// Vertex data for the scenes: the Toolkit's wall (spec §2.1), six-face room (§2.3) and torus patch
// (§2.4), a generated UV sphere, OBJ meshes, and the §8.4 per-vertex tangents for meshes.
//
// Every mesh is an indexed triangle list. GL quads and quad strips are split as the spec suggests:
// quad (a, b, c, d) -> (a, b, c), (a, c, d); strip quad k has a = v2k, b = v2k+1, c = v2k+3, d = v2k+2.
// Zero-area triangles (the torus strips' closing quad) are kept, as GL receives them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "programs/scene.h"

namespace cgprog {

using vec2 = std::array<float, 2>;

struct Mesh {
  std::vector<vec3> positions;
  std::vector<vec3> normals;     ///< per vertex (may be empty for the marker)
  std::vector<vec3> tangents;    ///< per vertex, TEXCOORD1 of C8E5v (may be empty)
  std::vector<vec2> texcoords;   ///< TEXCOORD0
  std::vector<vec2> parametric;  ///< torus only: the (s, t) patch coordinate C8E6v reads as POSITION
  std::vector<uint32_t> indices; ///< triangles, 3 indices each
  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return indices.size() / 3; }
};

/// §2.1: the 14 x 14 wall in z = 0, counter-clockwise from +z, texcoords covering [0,1]^2 once.
Mesh make_wall();
/// §2.3: the open room of six 14 x 14 faces with the table's per-face normals and tangents.
Mesh make_room();
/// §2.4 drawFlatPatch(rows = sides, columns = rings): one quad strip per column i with the pairs
/// (i*m, j*n), ((i+1)*m, j*n) for j = 0..sides and the closing pair (i*m, 0), ((i+1)*m, 0)
/// (m = 1.0f/rings, n = 1.0f/sides, in float as the C code). (2*sides + 4) * rings vertices.
/// Positions, normals, tangents and texcoords (-6s, 2t) are filled too, from the C8E6v formulas,
/// so other vertex programs can draw the torus.
Mesh make_torus_patch(int rings, int sides, float ring_radius, float tube_radius);
/// A UV sphere (y up, seam at -z, u = u_repeat * slice/slices, v = v_repeat * stack/stacks from the
/// south pole), outward normals; tangents are left empty (see compute_tangents).
Mesh make_uv_sphere(float radius, int slices, int stacks, float u_repeat = 1.0f, float v_repeat = 1.0f);

/// Result of the §8.4 tangent computation.
struct TangentReport {
  size_t degenerate_uv_triangles = 0;  ///< det = 0 (collinear or repeated texcoords): skipped
  size_t fallback_vertices = 0;        ///< no valid T: any unit vector perpendicular to N
  size_t split_vertices = 0;           ///< mirrored texcoords: a vertex copy per opposite handedness
};
/// §8.4 per-vertex tangents: per triangle T = (Δt2·e1 − Δt1·e2)/det (det = Δs1·Δt2 − Δs2·Δt1),
/// B = (Δs1·e2 − Δs2·e1)/det; triangles with det = 0 skipped; summed at vertices; Gram-Schmidt
/// against N; normalized; a perpendicular fallback where none. A vertex whose triangles disagree on
/// the handedness sign((N × T)·B) is split (the copy takes the triangles of the second sign).
/// Missing normals are computed first (area-weighted).
TangentReport compute_tangents(Mesh&);

struct ObjLimits {
  size_t max_elements = 10'000'000;      ///< per list: v, vt, vn, faces, triangles (polygons fan-split)
  size_t max_face_vertices = 1024;       ///< corners of one polygon
  size_t max_line_length = 1 << 16;
};
/// Wavefront OBJ: v, vt, vn and f (v, v/vt, v//vn, v/vt/vn; negative = relative; polygons fan-split
/// (0, k, k+1)); o, g, s, usemtl, mtllib, l, p are ignored. Normals are normalized; corners without
/// one get the area-weighted normal of their position. Tangents by compute_tangents.
/// Throws SceneError "FILE:LINE: message" (or "FILE: message").
Mesh read_obj(const std::string& path, const ObjLimits& limits = {});

/// Centre a mesh on its bounding-box centre and scale it to the given bounding-sphere radius.
void fit_mesh(Mesh&, float radius);

/// The geometry a scene names (shape "wall", "room", "torus", "sphere", "obj").
Mesh load_geometry(const Geometry&);

}  // namespace cgprog
