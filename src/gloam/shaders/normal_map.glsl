// normal_map.glsl -- the lecture's normal mapping: the shading normal read from a
// texture (linear RGB, n = 2 rgb - 1), in tangent space (the default) or object
// space (NORMAL_MAP_OBJECT).
//   tangent space: N the interpolated vertex normal, T the vertex tangent made
//   orthogonal to N (Gram-Schmidt, per fragment), B = w cross(N, T) with w the
//   handedness (mirrored UVs and mirroring transforms: -1); n = normalize(TBN m)
//   with m.xy scaled by u_normal_scale (glTF's normalTexture.scale).
//   object space: n = normalize(normal matrix * m).
// u_normal_green: +1 green up (OpenGL, glTF), -1 green down (DirectX).
// Shadows keep the geometric normal for their bias (shadows.glsl reads v_normal).
uniform sampler2D u_normal_map;
uniform float u_normal_scale;
uniform float u_normal_green;
#ifdef NORMAL_MAP_OBJECT
uniform mat3 u_normal_matrix;
#else
in vec4 v_tangent;
#endif

vec3 normal_from_map(vec3 N) {
    vec3 m = texture(u_normal_map, v_uv).rgb * 2.0 - 1.0;
    m.y *= u_normal_green;
#ifdef NORMAL_MAP_OBJECT
    return normalize(u_normal_matrix * m);
#else
    m.xy *= u_normal_scale;
    vec3 T = v_tangent.xyz - N * dot(N, v_tangent.xyz);
    float tl = length(T);
    if (tl < 1e-8) return N;   // no usable tangent (degenerate UVs)
    T /= tl;
    vec3 B = cross(N, T) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    return normalize(mat3(T, B, N) * m);
#endif
}
