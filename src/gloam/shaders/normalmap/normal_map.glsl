// normalmap/normal_map.glsl -- the `normal` plug of normal-mapped draws: the
// lecture's normal mapping, the shading normal read from a texture (linear RGB,
// n = 2 rgb - 1), in tangent space (the default) or object space (NORMAL_MAP_OBJECT).
//   tangent space: N the interpolated vertex normal, T the vertex tangent made
//   orthogonal to N (Gram-Schmidt, per fragment), B = w cross(N, T) with w the
//   handedness (mirrored UVs and mirroring transforms: -1); n = normalize(TBN m)
//   with m.xy scaled by the material's normal scale (glTF's normalTexture.scale).
//   object space: n = normalize(normal matrix * m).
// Reads: u_normal_map, v_uv; the object's normal scale and green sign (o_extra,
// core/object.glsl: +1 green up, OpenGL and glTF; -1 green down, DirectX);
// v_tangent or v_normal_matrix (normalmap/normal_map_vertex.glsl).
// Shadows keep the geometric normal for their offset (Surface.geometric).
uniform sampler2D u_normal_map;
#ifdef NORMAL_MAP_OBJECT
flat in mat3 v_normal_matrix;
#else
in vec4 v_tangent;
#endif

vec3 shading_normal(vec3 N) {
    vec3 m = texture(u_normal_map, v_uv).rgb * 2.0 - 1.0;
    m.y *= o_extra.y;
#ifdef NORMAL_MAP_OBJECT
    return normalize(v_normal_matrix * m);
#else
    m.xy *= o_extra.x;
    vec3 T = v_tangent.xyz - N * dot(N, v_tangent.xyz);
    float tl = length(T);
    if (tl < 1e-8) return N;   // no usable tangent (degenerate UVs)
    T /= tl;
    vec3 B = cross(N, T) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    return normalize(mat3(T, B, N) * m);
#endif
}
