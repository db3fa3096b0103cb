// envmap.glsl -- environment mapping: the lecture's cube maps, OpenGL's sphere
// maps and Blinn and Newell's lat-long maps, sampled by a world direction
// (gloam.envmap.mapping has the same functions in numpy).
// ENV_KIND: 0 cube (u_env_cube), 1 sphere (u_env_2d, view dependent: the
// direction is taken to eye space, GL_SPHERE_MAP), 2 equirectangular (u_env_2d).
// u_env_rotation: world -> map (the environment's rotation about +Y);
// u_env_intensity multiplies; lod: mip level (0 sharp .. u_env_max_lod).
#if ENV_KIND == 0
uniform samplerCube u_env_cube;
#else
uniform sampler2D u_env_2d;
#endif
uniform mat3 u_env_rotation;
uniform mat3 u_env_view;        // sphere maps: world -> eye rotation
uniform float u_env_intensity;
uniform float u_env_max_lod;

const float ENV_PI = 3.14159265358979;

vec3 env_sample(vec3 d_world, float lod) {
    vec3 d = u_env_rotation * d_world;
#if ENV_KIND == 0
    vec3 c = textureLod(u_env_cube, d, lod).rgb;
#elif ENV_KIND == 1
    vec3 r = normalize(u_env_view * d);
    float m = 2.0 * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0));
    vec2 st = m > 1e-6 ? r.xy / m + 0.5 : vec2(0.5, 1.0);
    vec3 c = textureLod(u_env_2d, st, lod).rgb;
#else
    vec3 n = normalize(d);
    float u = 0.5 + atan(n.x, -n.z) / (2.0 * ENV_PI);
    float v = 0.5 - asin(clamp(n.y, -1.0, 1.0)) / ENV_PI;   // 0 at the top row
    vec3 c = textureLod(u_env_2d, vec2(u, 1.0 - v), lod).rgb; // rows uploaded bottom-up
#endif
    return c * u_env_intensity;
}

#ifdef ENV_MATERIAL
// The material's reflection and refraction (V: surface -> eye, N: shading normal):
//   R = 2 (N.V) N - V (the lecture); T = refract(-V, N, 1 / ior), and with
//   refraction = "solid" refracted again where it leaves (refract_solid)
//   Fresnel (Schlick): F = F0 + (1 - F0)(1 - N.V)^5, F0 = ((ior - 1) / (ior + 1))^2
//   kr = reflect (* F with fresnel), kt = refract (* (1 - F) with fresnel)
//   mix:      c (1 - kr - kt) + kr E(R) + kt E(T)
//   multiply: c (1 - kr - kt) + (kr E(R) + kt E(T)) * albedo   (tinted, like a metal)
//   add:      c + kr E(R) + kt E(T)
uniform vec4 u_env_material;   // reflect, refract, ior, roughness
uniform int u_env_flags;       // bit 0: fresnel; bits 1-2: blend (0 mix, 1 multiply, 2 add);
                               // bit 3: refraction through a solid (two interfaces)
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
    if ((u_env_flags & 1) != 0) {
        float f0 = (ior - 1.0) / (ior + 1.0);
        f0 *= f0;
        float F = f0 + (1.0 - f0) * pow(1.0 - ndv, 5.0);
        kr *= F;
        kt *= 1.0 - F;
    }
    vec3 R = 2.0 * dot(N, V) * N - V;
    vec3 e = kr * env_sample(R, lod);
    if (kt > 0.0) {
        vec3 T = refract(-V, N, 1.0 / ior);
        if (dot(T, T) == 0.0) T = R;   // total internal reflection
        else if ((u_env_flags & 8) != 0) T = refract_solid(P, T, ior);
        e += kt * env_sample(T, lod);
    }
    int blend = (u_env_flags >> 1) & 3;
    float keep = max(1.0 - kr - kt, 0.0);
    if (blend == 1) return c * keep + e * albedo;
    if (blend == 2) return c + e;
    return c * keep + e;
}
#endif
