// fog/fog.glsl -- the lecture's fog blend: c = f c_surface + (1 - f) c_fog with f
// clamped to [0, 1] (gloam.techniques.fog.reference has the same formulas in numpy).
// Defines: FOG_MODE one of FOG_LINEAR, FOG_EXP, FOG_EXP2, FOG_HEIGHT, FOG_VOLUMETRIC;
//          FOG_PLANAR: z = |z_eye| instead of the distance to the eye;
//          FOG_TABLE: f looked up in a table over distance (linear, exp, exp2).
// Uniforms: u_fog_color (linear), u_fog_params (start, end, density, table range),
//           u_fog_height (falloff b, base height h0); the camera (core/camera.glsl).
// Plugged by fog/fog_color.glsl (the camera pass) and fog/fog_sky.glsl (the sky).
// Height fog: density d exp(-b (y - h0)) integrated along the ray from the eye
// (Filament's closed form). Volumetric: the march (volumetric.frag, then
// volumetric_blur.frag) left per low-resolution texel its in-scattered light
// and gradient in u_vol, its march length in u_vol_dist; this chunk upsamples
// the light with depth awareness, with the transmittance at this pixel's own
// distance, and composites c T + L_in.
#extension GL_ARB_texture_gather : enable
#include "core/camera.glsl"
uniform vec3 u_fog_color;
uniform vec4 u_fog_params;
uniform vec2 u_fog_height;
#ifdef FOG_TABLE
uniform sampler2D u_fog_table;   // N x 1, f at distances i / (N - 1) * range
#endif
#if FOG_MODE == FOG_VOLUMETRIC
#include "fog/volume_filter.glsl"
uniform sampler2D u_vol;         // rgb: in-scattered light, a: its gradient (packed)
uniform sampler2D u_vol_dist;    // march length per low-resolution texel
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
// The screen-space gradient (per pixel) of fog_surface_coord(dist) at this
// fragment: the plane of its surface, for volume_at. Called in uniform control
// flow (derivatives).
vec2 fog_surface_slope(float dist) {
    float q = fog_surface_coord(dist);
    return vec2(dFdx(q), dFdy(q));
}

// Depth-aware (joint bilateral) upsampling of the march's in-scattered light: the
// four low-resolution texels around this pixel with bilinear weights. A texel
// not on this fragment's surface (the plane through it, `slope` from
// fog_surface_slope; 0 for the sky, at one distance) is left out, so fog does not
// bleed across silhouettes, and its share is filled with the texels that are,
// carried to its place along their gradients: a linear gradient of the fog is
// reproduced up to the silhouette (a plain renormalised mean would hold the last
// texel's value there, a dark or bright line along it). A surface seen at a
// grazing angle, whose distance changes by more than any fixed fraction from
// texel to texel, keeps all four. Where no texel is on the surface (a feature
// thinner than a texel), the texel closest to the plane, its light scaled to this
// distance (nearest-depth upsampling). One gather of the lengths and one
// texelFetch per texel, straight code: llvmpipe runs a branch or a loop that no
// pixel of a block enters all the same (masked), so a cheaper path inside a
// surface would only add to it. q: fog_surface_coord(the distance); slope_texel:
// its slope per low-resolution texel; path: the transmittance's integral over
// the distance; scale_nearest: whether the nearest texel is scaled to it (not
// for the sky, where the texels on the surface marched the same length).
vec3 volume_light(float q, vec2 slope_texel, float path, bool scale_nearest) {
    float st = u_fog_params.z;   // sigma_t
    ivec2 hi = textureSize(u_vol, 0) - 1;
    vec2 p = gl_FragCoord.xy * u_vol_scale - 0.5;   // in texels
    vec2 base = floor(p);
    vec2 f = p - base;
    // the four lengths, in textureGather's order: offsets (0, 1) (1, 1) (1, 0) (0, 0)
    vec4 D4 = textureGather(u_vol_dist, (base + 1.0) / vec2(hi + 1));
    // over the texels on the surface (o: a texel's offset from base, w: its
    // weight, L its light, g its gradient, as its code): sums of w L, w g, w o
    vec3 sum = vec3(0.0);
    vec2 sum_g = vec2(0.0), sum_o = vec2(0.0);
    float wsum = 0.0;
    vec2 left_at = vec2(0.0);   // the bilinear share left out, times where it lies
    vec4 nearest = vec4(0.0);   // light and length of the texel closest to the plane
    float nearest_miss = 3.4e38;
    for (int k = 0; k < 4; ++k) {
        vec2 o = vec2(float(k & 1), float(k >> 1));
        float D = k == 0 ? D4.w : (k == 1 ? D4.z : (k == 2 ? D4.x : D4.y));
        vec4 v = texelFetch(u_vol, clamp(ivec2(base + o), ivec2(0), hi), 0);
        float miss = fog_surface_miss(D, q + dot(o - f, slope_texel));
        vec2 b = mix(1.0 - f, f, o);
        float w = b.x * b.y * fog_same_surface(miss);
        sum += w * v.rgb;
        sum_g += w * fog_gradient_code(v.a);
        sum_o += w * o;
        wsum += w;
        left_at += (b.x * b.y - w) * o;
        bool closer = miss < nearest_miss;
        nearest_miss = closer ? miss : nearest_miss;
        nearest = closer ? vec4(v.rgb, D) : nearest;
    }
    // the share left out, 1 - wsum, filled with the texels on the surface carried
    // along their gradient from where they lie (sum_o / wsum) to where it lies
    // (left_at / (1 - wsum)): their mean times 1 + g . (left_at - (1 - wsum) at)
    float inv = 1.0 / max(wsum, 1e-6);
    vec2 g = fog_gradient_of_code(sum_g * inv);   // their mean gradient
    float carry = max(1.0 + dot(g, left_at - (1.0 - wsum) * inv * sum_o), 0.0);
    // the nearest texel enters with a small weight: continuous where the last
    // texel on the surface fades out
    float scale = scale_nearest ? path / fog_path(st, nearest.w) : 1.0;
    return (carry * sum + (1e-3 * scale) * nearest.rgb) / (wsum + 1e-3);
}

// (in-scattered light, transmittance) along this pixel's ray, of length dist
// to a surface whose slope is `slope` (fog_surface_slope)
vec4 volume_at(float dist, vec2 slope) {
    float st = u_fog_params.z;   // sigma_t
    float x = st * dist;
    float T = exp(-x);
    float path = x > 1e-3 ? (1.0 - T) / st : dist * (1.0 - 0.5 * x);
    vec3 L = volume_light(fog_surface_coord(dist), slope / u_vol_scale, path, true);
    return vec4(L, T);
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

// the fog's distance to P: radial from the eye, along the axis (orthographic)
float fog_radial(vec3 P, float view_depth) {
    return u_ortho ? view_depth : length(P - u_eye);
}

// c: lit colour (linear); P: world position; view_depth: -z_eye; slope:
// fog_surface_slope(fog_radial(P, view_depth)), volumetric only
vec3 apply_fog(vec3 c, vec3 P, float view_depth, vec2 slope) {
    vec3 E = u_ortho ? P - u_view_dir * view_depth : u_eye;   // where the view ray starts
    float radial = fog_radial(P, view_depth);
#ifdef FOG_INSCATTER
    vec4 v = fog_inscatter(E, (P - E) / max(radial, 1e-20), radial);
    return c * v.a + v.rgb;
#elif FOG_MODE == FOG_VOLUMETRIC
    vec4 v = volume_at(radial, slope);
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
