// shadows/shadow_map_vertex.glsl -- the `vertex` plug of the shadow buffer
// (shadows/shadow_map.glsl).
// Per shadowed light slot k with one view (directional, spot), the vertex's
// shadow-map coordinate: the lecture's "transform each point to the light's
// frame", done once per vertex and interpolated (projective texturing: the
// homogeneous vec4 is interpolated and divided per fragment):
//   v_shadow[k]   = u_shadow_matrix[6k] * (P, 1)
//   v_shadow_n[k] = u_shadow_matrix[6k] * (N, 0)
// so the fragment applies its normal offset P + s N as v_shadow + s v_shadow_n
// (the matrix is linear) with s computed per fragment. Point lights (six views)
// pick their face per fragment from v_world instead.
uniform int u_shadow_faces[SHADOW_SLOTS];
uniform mat4 u_shadow_matrix[SHADOW_SLOTS * CUBE_VIEWS];
out vec4 v_shadow[SHADOW_SLOTS];
out vec4 v_shadow_n[SHADOW_SLOTS];

void shadow_vertex(vec3 P, vec3 N) {
    for (int k = 0; k < SHADOW_SLOTS; ++k) {
        bool one_view = u_shadow_faces[k] == 1;
        v_shadow[k] = one_view ? u_shadow_matrix[CUBE_VIEWS * k] * vec4(P, 1.0) : vec4(0.0);
        v_shadow_n[k] = one_view ? u_shadow_matrix[CUBE_VIEWS * k] * vec4(N, 0.0) : vec4(0.0);
    }
}
