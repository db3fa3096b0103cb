// fog/fog.glsl -- the lecture's fog blend: c = f c_surface + (1 - f) c_fog with f
// clamped to [0, 1] (gloam.techniques.fog.reference has the same formulas in numpy).
// Defines: FOG_MODE one of FOG_LINEAR, FOG_EXP, FOG_EXP2, FOG_HEIGHT, FOG_VOLUMETRIC;
//          FOG_PLANAR: z = |z_eye| instead of the distance to the eye;
//          FOG_TABLE: f looked up in a table over distance (linear, exp, exp2).
// Uniforms: u_fog_color (linear), u_fog_params (start, end, density, table range),
//           u_fog_height (falloff b, base height h0); the camera (core/camera.glsl).
// Plugged by fog/fog_color.glsl (the camera pass) and fog/fog_sky.glsl (the sky).
// Height fog: density d exp(-b (y - h0)) integrated along the ray from the eye
// (Filament's closed form). Volumetric: the march (volumetric.frag) left
// in-scattered light and transmittance per low-resolution pixel in u_vol; this
// chunk upsamples it with depth awareness and composites c T + L_in.
#extension GL_ARB_texture_gather : enable
#include "core/camera.glsl"
uniform vec3 u_fog_color;
uniform vec4 u_fog_params;
uniform vec2 u_fog_height;
#ifdef FOG_TABLE
uniform sampler2D u_fog_table;   // N x 1, f at distances i / (N - 1) * range
#endif
#if FOG_MODE == FOG_VOLUMETRIC
uniform sampler2D u_vol;         // rgb: in-scattered light, a: transmittance
uniform sampler2D u_vol_dist;    // march length per low-resolution pixel
uniform vec2 u_vol_scale;        // low-resolution size / full size
#endif

float fog_factor(float z) {
#ifdef FOG_TABLE
    float n = float(textureSize(u_fog_table, 0).x);
    float u = (clamp(z / u_fog_params.w, 0.0, 1.0) * (n - 1.0) + 0.5) / n;
    return texture(u_fog_table, vec2(u, 0.5)).r;
#elif FOG_MODE == FOG_LINEAR
    return clamp((u_fog_params.y - z) / (u_fog_params.y - u_fog_params.x), 0.0, 1.0);
#elif FOG_MODE == FOG_EXP
    return clamp(exp(-u_fog_params.z * z), 0.0, 1.0);
#else
    float x = u_fog_params.z * z;
    return clamp(exp(-x * x), 0.0, 1.0);
#endif
}

// optical depth of height fog from E along unit dir for a length D (inf: D < 0)
float height_optical_depth(vec3 E, vec3 dir, float D) {
    float b = u_fog_height.x;
    float scale = u_fog_params.z * exp(-b * (E.y - u_fog_height.y));
    if (D < 0.0) {   // to infinity: finite only looking up
        return dir.y > 1e-6 ? scale / (b * dir.y) : 1e30;
    }
    float x = b * dir.y * D;
    float g = abs(x) < 1e-5 ? 1.0 - 0.5 * x : (1.0 - exp(-x)) / x;
    return scale * D * g;
}

#if FOG_MODE == FOG_VOLUMETRIC
// Depth-aware upsampling: where the four low-resolution texels around this pixel
// lie at this fragment's distance (within 10 %), bilinear; otherwise the texel
// whose distance is closest (nearest-depth upsampling), so fog does not bleed
// across silhouettes. Two fetches: a gather of distances, one filtered fetch.
vec4 volume_at(float dist) {
    vec2 size = vec2(textureSize(u_vol, 0));
    vec2 p = gl_FragCoord.xy * u_vol_scale - 0.5;
    vec2 base = floor(p);
    vec4 d = textureGather(u_vol_dist, (base + 1.0) / size);  // (0,1) (1,1) (1,0) (0,0)
    vec4 rel = abs(d - dist) / max(dist, 1e-3);
    vec2 uv = (p + 0.5) / size;
    if (max(max(rel.x, rel.y), max(rel.z, rel.w)) > 0.1) {
        vec2 o = vec2(0.0, 1.0);
        float best = rel.x;
        if (rel.y < best) { best = rel.y; o = vec2(1.0, 1.0); }
        if (rel.z < best) { best = rel.z; o = vec2(1.0, 0.0); }
        if (rel.w < best) { o = vec2(0.0, 0.0); }
        uv = (base + o + 0.5) / size;
    }
    return texture(u_vol, uv);
}
#endif

#ifdef FOG_INSCATTER
// Volumetric fog's stand-in inside environment captures: the same medium's single
// scattering along the ray from E (unit dir, length D) without shadows, with no
// march. Ambient and directional lights: closed form, sigma_s S (1 - T) / sigma_t.
// Point and spot lights: in the angle phi about the light's closest point on the
// ray (t = t0 + h tan phi, dt / d^2 = dphi / h) the inverse-square peak is flat,
// so 8 Gauss-Legendre nodes in phi integrate E(t) pi p(theta) exp(-sigma_t t) dt
// accurately for any attenuation and cone. Returns (L_in, T) like the march.
#include "lighting/lights.glsl"
uniform vec2 u_fog_medium;   // albedo, anisotropy g (sigma_t: u_fog_params.z)
// 8-point Gauss-Legendre on [-1, 1] (exact for polynomials of degree 15)
const float FOG_GL_X[4] = float[4](0.1834346425, 0.5255324099, 0.7966664774, 0.9602898565);
const float FOG_GL_W[4] = float[4](0.3626837834, 0.3137066459, 0.2223810345, 0.1012285363);

float fog_phase(float cos_theta, float g) {   // Henyey-Greenstein
    float d = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) / (12.5663706 * d * sqrt(d));
}

vec4 fog_inscatter(vec3 E, vec3 dir, float D) {
    float st = u_fog_params.z;
    float ss = st * u_fog_medium.x;
    float g = u_fog_medium.y;
    float T = exp(-st * D);
    float through = st > 0.0 ? (1.0 - T) / st : D;
    vec3 L = ss * through * 0.25 * u_ambient;
#if NUM_LIGHTS > 0
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec3 Ld;
        if (u_light_position[i].w == 0.0) {
            vec3 Ei = light_incident(i, E, Ld);
            L += ss * through * 3.14159265 * fog_phase(dot(dir, Ld), g) * Ei;
            continue;
        }
        vec3 to = u_light_position[i].xyz - E;
        float t0 = dot(to, dir);
        float h = max(length(to - t0 * dir), 1e-3 * (1.0 + abs(t0)));
        float a = atan(-t0 / h);
        float b = atan((D - t0) / h);
        float mid = 0.5 * (a + b), half_width = 0.5 * (b - a);
        for (int k = 0; k < 8; ++k) {
            float x = (k < 4 ? -1.0 : 1.0) * FOG_GL_X[k & 3];
            float phi = mid + half_width * x;
            float c = cos(phi);
            float t = t0 + h * tan(phi);
            vec3 Ei = light_incident(i, E + dir * t, Ld);
            float w = FOG_GL_W[k & 3] * half_width * h / (c * c);
            L += ss * exp(-st * t) * 3.14159265 * fog_phase(dot(dir, Ld), g) * Ei * w;
        }
    }
#endif
    return vec4(L, T);
}
#endif

// c: lit colour (linear); P: world position; view_depth: -z_eye
vec3 apply_fog(vec3 c, vec3 P, float view_depth) {
    vec3 E = u_ortho ? P - u_view_dir * view_depth : u_eye;   // where the view ray starts
    float radial = u_ortho ? view_depth : length(P - E);
#ifdef FOG_INSCATTER
    vec4 v = fog_inscatter(E, (P - E) / max(radial, 1e-20), radial);
    return c * v.a + v.rgb;
#elif FOG_MODE == FOG_VOLUMETRIC
    vec4 v = volume_at(radial);
    return c * v.a + v.rgb;
#elif FOG_MODE == FOG_HEIGHT
    float f = exp(-height_optical_depth(E, (P - E) / max(radial, 1e-20), radial));
    return mix(u_fog_color, c, f);
#else
#ifdef FOG_PLANAR
    float f = fog_factor(view_depth);
#else
    float f = fog_factor(radial);
#endif
    return mix(u_fog_color, c, f);
#endif
}
