// shadow_map.glsl -- the shadow buffer (shadow mapping) for directional, spot
// and point lights, with hard, PCF and PCSS filters. Defines light_visibility().
//
// Each shadowed light owns a slot k < SHADOW_SLOTS: one depth texture, bound
// twice (u_shadow_cmp_k with hardware depth comparison, u_shadow_raw_k without,
// for the PCSS blocker search). Directional and spot lights use one view;
// point lights use six 90-degree views packed in a 3x2 atlas (face chosen by
// the major axis of P - light), which stands in for a cube depth map
// (moderngl cannot attach a cube face to a framebuffer).
//
// Per slot (arrays indexed by slot):
//   u_shadow_base[k]   first view of the slot in u_shadow_matrix / u_shadow_tile
//   u_shadow_faces[k]  1 or 6
//   u_shadow_params[k] x: constant bias (light depth), y: normal offset (texels),
//                      z: filter (0 hard, 1 pcf, 2 pcss), w: taps
//   u_shadow_size[k]   x: PCF radius (texels), y: light size (PCSS, see below),
//                      z: near, w: far (0 for orthographic)
//   u_shadow_light[k]  xyz: light position (point, spot) / direction towards the light,
//                      w: 1 perspective, 0 orthographic
//   u_shadow_texel[k]  world size of one texel at unit distance (perspective) or
//                      absolute (orthographic); used by normal offset
// Per view j: u_shadow_matrix[j] (world -> light clip), u_shadow_tile[j] (atlas uv
// offset xy and scale zw).
//
// PCSS follows Fernando, "Percentage-Closer Soft Shadows" (NVIDIA, 2005):
// blocker search over the region the light's area subtends, penumbra width
// w = size * (d_receiver - d_blocker) / d_blocker, then PCF of that width.
#ifndef SHADOW_SLOTS
#define SHADOW_SLOTS 0
#endif
#define SHADOW_MAX_VIEWS (SHADOW_SLOTS * 6)
#define POISSON_TAPS 32

#if SHADOW_SLOTS > 0
uniform int u_shadow_base[SHADOW_SLOTS];
uniform int u_shadow_faces[SHADOW_SLOTS];
uniform vec4 u_shadow_params[SHADOW_SLOTS];
uniform vec4 u_shadow_size[SHADOW_SLOTS];
uniform vec4 u_shadow_light[SHADOW_SLOTS];
uniform float u_shadow_texel[SHADOW_SLOTS];
uniform mat4 u_shadow_matrix[SHADOW_MAX_VIEWS];
uniform vec4 u_shadow_tile[SHADOW_MAX_VIEWS];
uniform sampler2DShadow u_shadow_cmp_0;
uniform sampler2D u_shadow_raw_0;
#endif
#if SHADOW_SLOTS > 1
uniform sampler2DShadow u_shadow_cmp_1;
uniform sampler2D u_shadow_raw_1;
#endif
#if SHADOW_SLOTS > 2
uniform sampler2DShadow u_shadow_cmp_2;
uniform sampler2D u_shadow_raw_2;
#endif
#if SHADOW_SLOTS > 3
uniform sampler2DShadow u_shadow_cmp_3;
uniform sampler2D u_shadow_raw_3;
#endif

const vec2 POISSON[POISSON_TAPS] = vec2[](
    vec2(-0.975402, -0.0711386), vec2(-0.920347, -0.41142), vec2(-0.883908, 0.217872),
    vec2(-0.884518, 0.568041), vec2(-0.811945, 0.90521), vec2(-0.792474, -0.779962),
    vec2(-0.614856, 0.386578), vec2(-0.580859, -0.208777), vec2(-0.53795, 0.716666),
    vec2(-0.515427, 0.0899991), vec2(-0.454634, -0.707938), vec2(-0.420942, 0.991272),
    vec2(-0.261147, 0.588488), vec2(-0.211219, 0.114841), vec2(-0.146336, -0.259194),
    vec2(-0.139439, -0.888668), vec2(0.0116886, 0.326395), vec2(0.0380566, 0.625477),
    vec2(0.0625935, -0.50853), vec2(0.125584, 0.0469069), vec2(0.169469, -0.997253),
    vec2(0.320597, 0.291055), vec2(0.359172, -0.633717), vec2(0.435713, -0.250832),
    vec2(0.507797, -0.916562), vec2(0.545763, 0.730216), vec2(0.56859, 0.11655),
    vec2(0.743156, -0.505173), vec2(0.736442, -0.189734), vec2(0.843562, 0.357036),
    vec2(0.865413, 0.763726), vec2(0.872005, -0.927)
);

// Interleaved gradient noise (Jimenez 2014): a per-pixel rotation of the disk.
float shadow_noise() {
    return fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
}

struct ShadowCoord {
    vec2 uv;       // atlas uv
    float depth;   // light depth of P in [0, 1]
    vec4 tile;     // atlas tile: offset xy, scale zw
    float z;       // linear light-space depth of P (world units)
};

float linear_depth(int k, float d) {
    vec4 sz = u_shadow_size[k];
    if (u_shadow_light[k].w < 0.5) return sz.z + d * (sz.w - sz.z);      // orthographic
    float ndc = d * 2.0 - 1.0;
    return 2.0 * sz.z * sz.w / (sz.w + sz.z - ndc * (sz.w - sz.z));   // perspective
}

ShadowCoord shadow_coord(int k, vec3 P, vec3 N) {
    vec4 light = u_shadow_light[k];
    vec3 to_light = light.w > 0.5 ? light.xyz - P : light.xyz;
    float dist = light.w > 0.5 ? length(to_light) : 1.0;
    vec3 L = to_light / max(length(to_light), 1e-20);
    // normal offset: move P along N by a texel-sized step, more at grazing angles
    float texel = u_shadow_texel[k] * dist;
    float sin_t = sqrt(max(1.0 - dot(N, L) * dot(N, L), 0.0));
    vec3 Po = P + N * (u_shadow_params[k].y * texel * max(sin_t, 0.2));
    int face = 0;
    if (u_shadow_faces[k] == 6) {
        vec3 d = Po - light.xyz;
        vec3 a = abs(d);
        if (a.x >= a.y && a.x >= a.z) face = d.x > 0.0 ? 0 : 1;
        else if (a.y >= a.z) face = d.y > 0.0 ? 2 : 3;
        else face = d.z > 0.0 ? 4 : 5;
    }
    int j = u_shadow_base[k] + face;
    vec4 c = u_shadow_matrix[j] * vec4(Po, 1.0);
    c.xyz /= c.w;
    ShadowCoord sc;
    sc.tile = u_shadow_tile[j];
    sc.uv = sc.tile.xy + (c.xy * 0.5 + 0.5) * sc.tile.zw;
    sc.depth = c.z * 0.5 + 0.5 - u_shadow_params[k].x;
    sc.z = linear_depth(k, c.z * 0.5 + 0.5);
    return sc;
}

// keep filter taps inside the view's atlas tile (half a texel in)
vec2 clamp_tile(vec2 uv, vec4 tile, vec2 texel) {
    return clamp(uv, tile.xy + 0.5 * texel, tile.xy + tile.zw - 0.5 * texel);
}

float shadow_pcf(sampler2DShadow cmp, ShadowCoord sc, float radius_texels, int taps) {
    vec2 texel = 1.0 / vec2(textureSize(cmp, 0));
    float a = 6.2831853 * shadow_noise();
    mat2 rot = mat2(cos(a), sin(a), -sin(a), cos(a));
    float sum = 0.0;
    for (int t = 0; t < taps; ++t) {
        vec2 uv = clamp_tile(sc.uv + rot * POISSON[t] * radius_texels * texel, sc.tile, texel);
        sum += texture(cmp, vec3(uv, sc.depth));
    }
    return sum / float(taps);
}

// Light size as seen from the shadow map, for PCSS (u_shadow_size.y):
// orthographic: tan(angle / 2) in world units per unit depth, divided by the
// view width (uv per world unit); perspective: light radius / view width at unit
// distance (uv * distance per world unit).
float shadow_pcss(sampler2DShadow cmp, sampler2D raw, int k, ShadowCoord sc, int taps) {
    vec2 texel = 1.0 / vec2(textureSize(cmp, 0));
    bool persp = u_shadow_light[k].w > 0.5;
    float size = u_shadow_size[k].y;
    float near = u_shadow_size[k].z;
    float zr = sc.z;
    // 1. blocker search over the light's footprint on the near plane
    float search = persp ? size * (zr - near) / (zr * near) : size * (zr - near);
    search = clamp(search * sc.tile.z, texel.x, 48.0 * texel.x);
    float a = 6.2831853 * shadow_noise();
    mat2 rot = mat2(cos(a), sin(a), -sin(a), cos(a));
    float blockers = 0.0;
    float zsum = 0.0;
    for (int t = 0; t < taps; ++t) {
        vec2 uv = clamp_tile(sc.uv + rot * POISSON[t] * search, sc.tile, texel);
        float d = texture(raw, uv).r;
        if (d < sc.depth) {
            blockers += 1.0;
            zsum += linear_depth(k, d);
        }
    }
    if (blockers == 0.0) return 1.0;
    float zb = zsum / blockers;
    // 2. penumbra width from similar triangles, in uv of the view
    float w = persp ? size * (zr - zb) / zb / zr : size * (zr - zb);
    float radius = max(w * sc.tile.z / texel.x, 0.5);
    // 3. PCF of that width
    return shadow_pcf(cmp, sc, min(radius, 64.0), taps);
}

// kind: the slot's filter, a compile-time constant (SHADOW_FILTER_k: 0 hard,
// 1 pcf, 2 pcss) so each program carries only the filter it uses; radius and
// taps stay uniforms.
float shadow_lookup(sampler2DShadow cmp, sampler2D raw, int k, int kind, vec3 P, vec3 N) {
    ShadowCoord sc = shadow_coord(k, P, N);
    if (sc.depth >= 1.0) return 1.0;   // beyond the light's far plane: unshadowed
    int taps = int(u_shadow_params[k].w);
    if (kind == 0) return texture(cmp, vec3(sc.uv, sc.depth));
    if (kind == 1) return shadow_pcf(cmp, sc, u_shadow_size[k].x, taps);
    return shadow_pcss(cmp, raw, k, sc, taps);
}

float shadow_map_visibility(int k, vec3 P, vec3 N) {
#if SHADOW_SLOTS > 0
    if (k == 0) return shadow_lookup(u_shadow_cmp_0, u_shadow_raw_0, 0, SHADOW_FILTER_0, P, N);
#endif
#if SHADOW_SLOTS > 1
    if (k == 1) return shadow_lookup(u_shadow_cmp_1, u_shadow_raw_1, 1, SHADOW_FILTER_1, P, N);
#endif
#if SHADOW_SLOTS > 2
    if (k == 2) return shadow_lookup(u_shadow_cmp_2, u_shadow_raw_2, 2, SHADOW_FILTER_2, P, N);
#endif
#if SHADOW_SLOTS > 3
    if (k == 3) return shadow_lookup(u_shadow_cmp_3, u_shadow_raw_3, 3, SHADOW_FILTER_3, P, N);
#endif
    return 1.0;
}
