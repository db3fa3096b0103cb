// lighting/blinn_phong.glsl -- the `shade` plug: the lecture's "ambient +
// diffuse + specular" per light:
//   ambient + sum_i visibility_i * radiance_i * (kd max(N.L, 0) + ks max(N.H, 0)^shininess)
// with radiance_i = colour * intensity * spot cone / (c + l d + q d^2).
// As in OpenGL's fixed-function lighting, the specular term is zero where N.L <= 0.
// Reads: lighting/lights.glsl uniforms, a Surface, P (world), V (unit, surface ->
// eye); light_visibility() from the `visibility` plug (shadows, or 1).
#include "lighting/lights.glsl"

vec3 shade(Surface s, vec3 P, vec3 V) {
    vec3 color = u_ambient * s.ambient;
#if NUM_LIGHTS > 0
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec3 L;
        vec3 radiance = light_incident(i, P, L);
        float ndl = dot(s.normal, L);
        if (ndl <= 0.0) continue;
        vec3 H = normalize(L + V);
        float spec = pow(max(dot(s.normal, H), 0.0), s.shininess);
        float vis = light_visibility(i, P, s.geometric);
        color += vis * radiance * (s.albedo * ndl + s.specular * spec);
    }
#endif
    return color;
}
