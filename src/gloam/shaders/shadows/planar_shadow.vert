// shadows/planar_shadow.vert -- a shadow caster flattened onto the receiver's plane
// by the projective shadow matrix M = (p.L) I - L p^T (gloam.techniques.shadows.planar),
// then seen by the camera. Two clip distances cut what must not cast:
//   0: p.V, the caster's height above the plane (parts below it cast nothing),
//   1: w of M V = (p.L) - (p.V) lw (parts beyond a point light would project
//      through it as "anti-shadows").
// Both are linear in V, as is clip space here, so the clip is exact. The receiver
// itself (u_receiver, its object index) casts nothing onto itself.
// Reads: in_position; the object record (core/object_vertex.glsl).
in vec3 in_position;
#include "core/object_vertex.glsl"

uniform mat4 u_view;
uniform mat4 u_proj;
uniform mat4 u_planar_matrix;   // M
uniform vec4 u_plane;           // p = (a, b, c, d), unit normal
uniform int u_receiver;         // the receiving object's index

void main() {
    object_setup();
    vec4 world = g_model * vec4(in_position, 1.0);
    vec4 flat_ = u_planar_matrix * world;
    bool self_ = int(i_specular.a + 0.5) == u_receiver;
    gl_ClipDistance[0] = self_ ? -1.0 : dot(u_plane, world);
    gl_ClipDistance[1] = flat_.w;
    gl_Position = u_proj * (u_view * flat_);
}
