// mesh.vert -- transforms a mesh vertex for every mesh pass (forward, AOV, bare).
// Reads: in_position, in_normal, in_uv (object space); u_model, u_normal_matrix,
//        u_view, u_proj.
// Writes: v_world (world position), v_normal (world normal, not normalized),
//         v_uv, v_view_depth (-z in eye space: distance along the camera axis);
//         v_shadow[] with USE_SHADOW_MAPS (shadow_map_vertex.glsl); v_tangent
//         (world tangent, handedness) with HAS_NORMAL_MAP; v_color (linear RGBA
//         vertex colour, from in_color) with HAS_VERTEX_COLOR.
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;

uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out float v_view_depth;
#ifdef HAS_NORMAL_MAP
in vec4 in_tangent;       // xyz: unit tangent (along +u), w: handedness
uniform float u_handedness; // -1 when the model matrix mirrors (det < 0)
out vec4 v_tangent;
#endif
#ifdef HAS_VERTEX_COLOR
in vec4 in_color;
out vec4 v_color;
#endif
#ifdef USE_SHADOW_MAPS
#include "shadow_map_vertex.glsl"
#endif

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    vec4 eye = u_view * world;
    v_world = world.xyz;
    v_normal = u_normal_matrix * in_normal;
    v_uv = in_uv;
#ifdef HAS_VERTEX_COLOR
    v_color = in_color;
#endif
#ifdef HAS_NORMAL_MAP
    v_tangent = vec4(mat3(u_model) * in_tangent.xyz, in_tangent.w * u_handedness);
#endif
    v_view_depth = -eye.z;
    gl_Position = u_proj * eye;
#ifdef USE_SHADOW_MAPS
    shadow_vertex(world.xyz, v_normal);
#endif
}
