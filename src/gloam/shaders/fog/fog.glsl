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

// c: lit colour (linear); P: world position; view_depth: -z_eye
vec3 apply_fog(vec3 c, vec3 P, float view_depth) {
    vec3 E = u_ortho ? P - u_view_dir * view_depth : u_eye;   // where the view ray starts
    float radial = u_ortho ? view_depth : length(P - E);
#if FOG_MODE == FOG_VOLUMETRIC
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
