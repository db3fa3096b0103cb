// envmap/env_material.glsl -- the environment's `color` hook for reflective and
// refractive materials (after lighting, before fog).
// Reads: the Surface (albedo, shading normal), V, P; u_env_* (envmap/envmap.glsl).
#include "envmap/envmap.glsl"

// The material's reflection and refraction (V: surface -> eye, N: shading normal):
//   R = 2 (N.V) N - V (the lecture); T = refract(-V, N, 1 / ior), and with
//   refraction = "solid" refracted again where it leaves (refract_solid)
//   Fresnel (Schlick): F = F0 + (1 - F0)(1 - N.V)^5, F0 = ((ior - 1) / (ior + 1))^2
//   kr = reflect (* F with fresnel), kt = refract (* (1 - F) with fresnel)
//   E(): env_sample_pixel, at least at the roughness' level (roughness * u_env_max_lod)
//   mix:      c (1 - kr - kt) + kr E(R) + kt E(T)
//   multiply: c (1 - kr - kt) + (kr E(R) + kt E(T)) * albedo   (tinted, like a metal)
//   add:      c + kr E(R) + kt E(T)
uniform vec4 u_env_material;   // reflect, refract, ior, roughness
uniform int u_env_flags;       // ENV_FLAG_FRESNEL; the blend (ENV_BLEND_*) at ENV_BLEND_SHIFT;
                               // ENV_FLAG_SOLID: refraction through a solid (two interfaces)
uniform vec4 u_env_solid;      // the object's bounding sphere: centre xyz, radius

// Refraction through a solid object, approximated by its bounding sphere (exact
// for a sphere): in at P along T1 = refract(-V, N, 1/ior), out where T1 leaves the
// sphere, refracted again (or reflected inside at total internal reflection).
vec3 refract_solid(vec3 P, vec3 T1, float ior) {
    vec3 oc = P - u_env_solid.xyz;
    float b = dot(T1, oc);
    float cc = dot(oc, oc) - u_env_solid.w * u_env_solid.w;
    float t = -b + sqrt(max(b * b - cc, 0.0));
    vec3 X = P + T1 * t;
    vec3 Nx = normalize(X - u_env_solid.xyz);          // outward at the exit
    vec3 T2 = refract(T1, -Nx, ior);
    return dot(T2, T2) == 0.0 ? reflect(T1, -Nx) : T2;
}

vec3 apply_envmap(vec3 c, vec3 albedo, vec3 N, vec3 V, vec3 P) {
    float ndv = clamp(dot(N, V), 0.0, 1.0);
    float kr = u_env_material.x;
    float kt = u_env_material.y;
    float ior = u_env_material.z;
    float lod = u_env_material.w * u_env_max_lod;
    if ((u_env_flags & ENV_FLAG_FRESNEL) != 0) {
        float f0 = (ior - 1.0) / (ior + 1.0);
        f0 *= f0;
        float F = f0 + (1.0 - f0) * pow(1.0 - ndv, 5.0);
        kr *= F;
        kt *= 1.0 - F;
    }
    vec3 R = 2.0 * dot(N, V) * N - V;
    vec3 e = kr * env_sample_pixel(R, lod);
    if (u_env_material.y > 0.0) {   // a uniform test: env_sample_pixel takes derivatives
        vec3 T = refract(-V, N, 1.0 / ior);
        if (dot(T, T) == 0.0) T = R;   // total internal reflection
        else if ((u_env_flags & ENV_FLAG_SOLID) != 0) T = refract_solid(P, T, ior);
        e += kt * env_sample_pixel(T, lod);
    }
    int blend = (u_env_flags >> ENV_BLEND_SHIFT) & 3;
    float keep = max(1.0 - kr - kt, 0.0);
    if (blend == ENV_BLEND_MULTIPLY) return c * keep + e * albedo;
    if (blend == ENV_BLEND_ADD) return c + e;
    return c * keep + e;
}

vec3 env_color(vec3 c, Surface s, vec3 P, vec3 V) {
    return apply_envmap(c, s.albedo, s.normal, V, P);
}
