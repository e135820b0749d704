// The Toolkit's matrices, computed as GLU computes them (SGI/Mesa libGLU):
//   gluPerspective(fovy, aspect, zNear, zFar): in double, radians = fovy/2 * pi/180,
//     cotangent = cos(radians)/sin(radians); m00 = cotangent/aspect, m11 = cotangent,
//     m22 = -(zFar+zNear)/deltaZ, m23 = -1 (row 3, col 2 in GL's column-major), m32 = -2 zNear zFar/deltaZ;
//     then stored as float (glMultMatrixd onto an identity float stack).
//   gluLookAt(eye, center, up): in float: forward = center - eye, normalize (v /= sqrt(dot));
//     side = forward x up, normalize; up' = side x forward; rows (side, up', -forward), then
//     glTranslated(-eye) multiplied on the right, in float.
//   The tracked modelViewProj = P x V (x M, identity in the examples), a float matrix product.
#pragma once

#include "pipeline/cg_types.h"
#include "programs/scene.h"

namespace cgprog {

cg::float4x4_t<float> glu_perspective(double fovy_degrees, double aspect, double z_near, double z_far);
cg::float4x4_t<float> glu_look_at(const vec3& eye, const vec3& center, const vec3& up);
cg::float4x4_t<float> translate(const vec3& t);
/// Projection for the camera; aspect 0 means width / height.
cg::float4x4_t<float> projection(const Camera&, int width, int height);
/// P x V for the scene's camera.
cg::float4x4_t<float> model_view_projection(const Scene&);

}  // namespace cgprog
