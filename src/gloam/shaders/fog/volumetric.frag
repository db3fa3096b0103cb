// fog/volumetric.frag -- volumetric fog, one low-resolution pixel per fragment: the
// view ray is marched from the camera to the surface (u_vol_dist) in `steps`
// jittered steps. Per step, the in-scattering of every light, through its shadow
// buffer when it has one (so occluders cast shafts), with the Henyey-Greenstein
// phase; Beer's law for the transmittance. Integrated per step in closed form
// (Hillaire 2015), exact for a homogeneous, unoccluded medium:
//   L += T * sigma_s * S * (1 - exp(-sigma_t dt)) / sigma_t,   T *= exp(-sigma_t dt)
//   S = sum_i pi p(theta_i) E_i vis_i + ambient / 4
// (pi: gloam's lights carry no 1/pi, see gloam.techniques.fog.reference).
// Output: frag_color = (L, D), the in-scattered light and the march length;
// frag_end = (|E|, path(D)): the luminance of E = sigma_s S at the ray's end (the
// last step), the rate at which L grows with the length there, and the
// integral of the transmittance over the ray (fog/volume_filter.glsl), so that
// the blur and the upsample can carry L to a neighbouring ray's length. The
// transmittance is exp(-sigma_t D) exactly (a homogeneous medium): fog/fog.glsl
// recomputes it at each pixel's own distance.
#define SHADOW_FROM_WORLD
#include "core/view_ray.glsl"
#include "fog/volume_filter.glsl"
#include "lighting/lights.glsl"
#ifdef USE_SHADOW_MAPS
#include "shadows/shadow_map.glsl"
#endif
uniform sampler2D u_vol_dist;
uniform vec4 u_vol_params;    // sigma_t (density), albedo, anisotropy g, steps
uniform vec2 u_vol_seed;      // jitter offset from the seed
layout(location = 0) out vec4 frag_color;
layout(location = 1) out vec4 frag_end;

const float PI = 3.14159265;

float henyey_greenstein(float cos_theta, float g) {
    float denom = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(denom));
}

// light i's in-scattering is constant along a ray (compile-time, per light)
bool march_constant(int i) {
#ifdef USE_SHADOW_MAPS
    return LIGHT_DIRECTIONAL(i) && !SLOT_LIGHT(i);
#else
    return LIGHT_DIRECTIONAL(i);
#endif
}

void main() {
    vec2 size = vec2(textureSize(u_vol_dist, 0));
    vec3 origin, dir;
    view_ray(origin, dir);
    float D = texelFetch(u_vol_dist, ivec2(gl_FragCoord.xy), 0).r;
    int steps = int(u_vol_params.w);
    float dt = D / float(steps);
    float sigma_t = u_vol_params.x;
    float sigma_s = sigma_t * u_vol_params.y;
    float g = u_vol_params.z;
    float step_t = exp(-sigma_t * dt);
    float through = sigma_t > 0.0 ? (1.0 - step_t) / sigma_t : dt;
    // one step offset per pixel, stratified over each 3 x 3 block and each run of
    // 3 along a row or a column (an orthogonal Latin square picks 1 of 9 strata:
    // the blur averages 3 x 3 texels, and only a row or a column of them beside a
    // silhouette), jittered within its stratum by interleaved gradient noise;
    // the seed shifts both
    vec2 q = gl_FragCoord.xy + u_vol_seed;
    ivec2 c = ivec2(floor(q)) % 3;
    float stratum = float(3 * ((c.x + c.y) % 3) + (c.x + 2 * c.y) % 3);
    float ign = fract(52.9829189 * fract(dot(q, vec2(0.06711056, 0.00583715))));
    float jitter = (stratum + ign) / 9.0;
#ifdef USE_SHADOW_MAPS
    // light-clip coordinates are affine along the ray: c(t) = c0 + t cd, per slot
    vec4 c0[SHADOW_SLOTS];
    vec4 cd[SHADOW_SLOTS];
    for (int k = 0; k < SHADOW_SLOTS; ++k) {
        c0[k] = u_shadow_matrix[CUBE_VIEWS * k] * vec4(origin, 1.0);
        cd[k] = u_shadow_matrix[CUBE_VIEWS * k] * vec4(dir, 0.0);
    }
#endif
    // the lights whose in-scattering is the same at every step (directional, no
    // shadow buffer: the same E and phase angle all along the ray) and the
    // ambient term, summed once: S0 * sum of T over the steps
    vec3 S0 = 0.25 * u_ambient;
#if NUM_LIGHTS > 0
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        if (march_constant(i)) {   // literal per light once the loop is unrolled
            vec3 Ld;
            vec3 E = light_incident(i, origin, Ld);
            S0 += (PI * henyey_greenstein(dot(dir, Ld), g)) * E;
        }
    }
#endif
    vec3 L = vec3(0.0);
    vec3 S_end = vec3(0.0);
    float T = 1.0;
    float T_sum = 0.0;
    for (int s = 0; s < steps; ++s) {
        float t = (float(s) + jitter) * dt;
        vec3 P = origin + dir * t;
        vec3 S = vec3(0.0);
#if NUM_LIGHTS > 0
        float vis[NUM_LIGHTS];
        for (int i = 0; i < NUM_LIGHTS; ++i) vis[i] = 1.0;
#ifdef USE_SHADOW_MAPS
        shadow_march_slots(P, t, c0, cd, vis);
#endif
        for (int i = 0; i < NUM_LIGHTS; ++i) {
            if (!march_constant(i)) {
                vec3 Ld;
                vec3 E = light_incident(i, P, Ld);
                S += (PI * henyey_greenstein(dot(dir, Ld), g) * vis[i]) * E;
            }
        }
#endif
        L += T * S;
        S_end = S;
        T_sum += T;
        T *= step_t;
    }
    frag_color = vec4(sigma_s * through * (L + T_sum * S0), D);
    frag_end = vec4(fog_luminance(sigma_s * (S_end + S0)), fog_path(sigma_t, D), 0.0, 0.0);
}
