// core/fullscreen.vert -- one triangle covering the viewport (no vertex buffer:
// gl_VertexID 0, 1, 2), at the far plane, for screen passes. With VIEW_RAY it
// also passes the world points of the near and far planes under each vertex
// (u_inv_view_proj): both planes map affinely to the screen, so interpolated
// they give every pixel's camera ray without a per-pixel matrix (view_ray.glsl).
#ifdef VIEW_RAY
uniform mat4 u_inv_view_proj;
out vec3 v_near_point;
out vec3 v_far_point;
#endif

void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
#ifdef VIEW_RAY
    vec4 a = u_inv_view_proj * vec4(p, -1.0, 1.0);
    vec4 b = u_inv_view_proj * vec4(p, 1.0, 1.0);
    v_near_point = a.xyz / a.w;
    v_far_point = b.xyz / b.w;
#endif
    gl_Position = vec4(p, 1.0, 1.0);
}
