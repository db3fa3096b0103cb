// core/depth.vert -- the vertex stage of depth-only passes (shadow buffers):
// the position through the object's world matrix, the light's view and projection.
// Reads: in_position; the object record's matrix (core/object_vertex.glsl); u_view, u_proj.
in vec3 in_position;
#include "core/object_vertex.glsl"
uniform mat4 u_view;
uniform mat4 u_proj;

void main() {
    object_setup();
    gl_Position = u_proj * (u_view * (g_model * vec4(in_position, 1.0)));
}
