// normalmap/normal_map_vertex.glsl -- the `vertex` hook of normal-mapped draws:
// the tangent frame's inputs for normalmap/normal_map.glsl. Tangent space: the
// world tangent and its handedness (the vertex's w times the object's, -1 when
// its transform mirrors: i_extra.z). Object space: the normal matrix.
// Reads: in_tangent (xyz unit tangent along +u, w handedness); g_model,
// g_normal_matrix (core/object_vertex.glsl).
#ifdef NORMAL_MAP_OBJECT
flat out mat3 v_normal_matrix;
#else
in vec4 in_tangent;
out vec4 v_tangent;
#endif

void normal_map_vertex(vec3 P, vec3 N) {
#ifdef NORMAL_MAP_OBJECT
    v_normal_matrix = g_normal_matrix;
#else
    v_tangent = vec4(mat3(g_model) * in_tangent.xyz, in_tangent.w * i_extra.z);
#endif
}
