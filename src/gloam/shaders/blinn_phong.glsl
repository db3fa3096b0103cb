// blinn_phong.glsl -- the lecture's "ambient + diffuse + specular" per light:
//   ambient + sum_i visibility_i * radiance_i * (kd max(N.L, 0) + ks max(N.H, 0)^shininess)
// with radiance_i = colour * intensity * spot cone / (c + l d + q d^2).
// As in OpenGL's fixed-function lighting, the specular term is zero where N.L <= 0.
// Reads: lights.glsl uniforms, a Surface, P (world), V (unit, surface -> eye).
#include "lights.glsl"
#include "shadows.glsl"

vec3 shade_blinn_phong(Surface s, vec3 P, vec3 V) {
    vec3 color = u_ambient * s.ambient;
#if NUM_LIGHTS > 0
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec4 lp = u_light_position[i];
        vec3 to_light = lp.xyz - P * lp.w;          // directional: w = 0
        float d2 = dot(to_light, to_light);
        float inv_d = inversesqrt(d2);
        vec3 L = to_light * inv_d;
        float ndl = dot(s.normal, L);
        if (ndl <= 0.0) continue;
        vec3 k = u_light_atten[i];
        float d = d2 * inv_d;
        float falloff = 1.0 / (k.x + k.y * d + k.z * d2);
        // spot cone: smoothstep from the outer to the inner half-angle
        vec4 spot = u_light_spot[i];
        float cos_a = dot(-L, spot.xyz);
        float t = clamp((cos_a - spot.w) / max(u_light_spot_inner[i] - spot.w, 1e-6), 0.0, 1.0);
        falloff *= t * t * (3.0 - 2.0 * t);
        vec3 H = normalize(L + V);
        float spec = pow(max(dot(s.normal, H), 0.0), s.shininess);
        float vis = light_visibility(i, P, s.normal);
        color += (vis * falloff) * u_light_color[i] * (s.albedo * ndl + s.specular * spec);
    }
#endif
    return color;
}
