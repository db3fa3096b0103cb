// core/mesh.vert -- the vertex stage of every mesh pass (camera, AOV, bare,
// the fog's distance pass).
// Reads:  in_position, in_normal, in_uv (object space, per vertex); the object
//         record (core/object_vertex.glsl, per instance); u_view, u_proj.
// Writes: v_world (world position), v_normal (world normal, not normalized),
//         v_uv, v_color (HAS_VERTEX_COLOR), v_view_depth (-z in eye space: the distance along the camera
//         axis), the object's record (flat), then the `vertex` plug's outputs
//         (shadow-buffer coordinates, tangents).
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
#include "core/object_vertex.glsl"
#ifdef HAS_VERTEX_COLOR
in vec4 in_color;         // linear RGBA
out vec4 v_color;
#endif

uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out float v_view_depth;

#plug vertex

void main() {
    object_setup();
    vec4 world = g_model * vec4(in_position, 1.0);
    vec4 eye = u_view * world;
    v_world = world.xyz;
    v_normal = g_normal_matrix * in_normal;
    v_uv = in_uv;
#ifdef HAS_VERTEX_COLOR
    v_color = in_color;
#endif
    v_view_depth = -eye.z;
    gl_Position = u_proj * eye;
    plug_vertex(world.xyz, v_normal);
}
