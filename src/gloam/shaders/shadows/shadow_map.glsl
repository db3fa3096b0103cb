// shadows/shadow_map.glsl -- the shadow buffer (shadow mapping) for directional, spot
// and point lights, with hard, PCF and PCSS filters. Defines
// shadow_map_visibility(k, P, N), the visibility of the light in slot k.
//
// Each shadowed light owns a slot k < SHADOW_SLOTS: one depth texture, bound
// twice (u_shadow_cmp_k with hardware depth comparison, u_shadow_raw_k without,
// for the hard test and the PCSS blocker search), and for PCSS with a light size a second one of
// the casters' back faces (u_shadow_bcmp_k / u_shadow_braw_k, SHADOW_BACK_k 1:
// shadow_pcss's step 4). Directional and spot lights use one view, whose
// coordinate comes interpolated from the vertex stage (v_shadow[k],
// shadow_map_vertex.glsl); point lights use six 90-degree views packed in a 3x2
// atlas, the face chosen per fragment by the major axis of P - light, which
// stands in for a cube depth map (moderngl cannot attach a cube face to a
// framebuffer). Compile-time per slot: SHADOW_FILTER_k (FILTER_HARD, _PCF, _PCSS)
// and SHADOW_CUBE_k (1 for a point light), so a program carries only what its
// lights use; radius and tap count stay uniforms.
//
// Per slot (arrays indexed by slot):
//   u_shadow_params[k] x: constant bias (light depth), y: normal offset (texels),
//                      z: filter (0 hard, 1 pcf, 2 pcss), w: taps
//   u_shadow_size[k]   x: PCF radius (texels), y: light size (PCSS, see below),
//                      z: near, w: far
//   u_shadow_light[k]  xyz: light position (point, spot) / direction towards the light,
//                      w: 1 perspective, 0 orthographic
//   u_shadow_texel[k]  world size of one texel at unit distance (perspective) or
//                      absolute (orthographic); scales the normal offset
// Per view j = 6k + face: u_shadow_matrix[j] (world -> light clip); the fragment
// stages read a one-view slot's (j = 6k) and place a point light's in closed
// form (cube_ndc).
// Taps: a golden-angle spiral of n rings (n a uniform), turned and jittered per
// pixel (shadow_pcf).
//
// PCF filters with a per-pixel turned disc (interleaved gradient noise). No
// "early bail" (a few taps deciding fully lit / shadowed pixels): measured on
// llvmpipe, a per-pixel loop count doubles the cost instead of saving it.
// PCSS follows Fernando, "Percentage-Closer Soft Shadows" (NVIDIA, 2005):
// blocker search over the region the light's area subtends, penumbra width
// w = size * (d_receiver - d_blocker) / d_blocker, then PCF of that width. One
// refinement: a search tap counts as a blocker only if it lies inside the cone
// from P to the light at its own depth (plain PCSS averages every nearer texel
// of the search disc, which widens penumbrae; measured against the ray-traced
// reference this brings the widths from +50 % to within a pixel). And every tap
// of PCF and PCSS compares against the receiver's tangent plane (receiver_plane),
// and the search runs more passes where it found nothing but the bounds could
// not rule a blocker out (the outer penumbra).
#ifndef SHADOW_SLOTS
#define SHADOW_SLOTS 0
#endif
#include "lighting/lights.glsl"
// SHADOW_SOFT_k: the channel of slot k's light in the screen-space filtered
// visibility (techniques/shadows/filtered.py), -1 when it is not filtered.
// Compile-time, because llvmpipe runs both sides of a branch: the forward pass
// must not contain the taps of a light it reads from the filter, nor the
// pre-pass those of a light it does not filter (shadow_slot).
#ifndef SHADOW_SOFT_0
#define SHADOW_SOFT_0 -1
#endif
#ifndef SHADOW_SOFT_1
#define SHADOW_SOFT_1 -1
#endif
#ifndef SHADOW_SOFT_2
#define SHADOW_SOFT_2 -1
#endif
#ifndef SHADOW_SOFT_3
#define SHADOW_SOFT_3 -1
#endif
// SHADOW_LIGHT_k: the index (lights.glsl) of slot k's light; SLOT_LIGHT(i): whether
// light i has a slot (a literal test once i is).
#ifndef SHADOW_LIGHT_0
#define SHADOW_LIGHT_0 -1
#endif
#ifndef SHADOW_LIGHT_1
#define SHADOW_LIGHT_1 -1
#endif
#ifndef SHADOW_LIGHT_2
#define SHADOW_LIGHT_2 -1
#endif
#ifndef SHADOW_LIGHT_3
#define SHADOW_LIGHT_3 -1
#endif
#define SLOT_LIGHT(i) ((i) == SHADOW_LIGHT_0 || (i) == SHADOW_LIGHT_1 || (i) == SHADOW_LIGHT_2 || (i) == SHADOW_LIGHT_3)
#if defined(USE_SOFT_VIS) && !defined(SOFT_VIS_OUTPUT)
#define READ_SOFT_VIS
uniform sampler2D u_soft_vis;   // the filtered visibility, channel SHADOW_SOFT_k
#endif
#define SHADOW_MAX_VIEWS (SHADOW_SLOTS * CUBE_VIEWS)

#if SHADOW_SLOTS > 0
#ifndef SHADOW_FROM_WORLD
in vec4 v_shadow[SHADOW_SLOTS];
in vec4 v_shadow_n[SHADOW_SLOTS];
#endif
uniform float u_shadow_texel[SHADOW_SLOTS];
uniform vec4 u_shadow_params[SHADOW_SLOTS];
uniform vec4 u_shadow_size[SHADOW_SLOTS];
uniform vec4 u_shadow_light[SHADOW_SLOTS];
uniform mat4 u_shadow_matrix[SHADOW_MAX_VIEWS];
uniform vec4 u_shadow_moment[SHADOW_SLOTS];
// a point light's moments (a cube map: moments.py); a slot without one names this,
// which no read reaches (the filter and the cube flag are literals per slot)
uniform samplerCube u_shadow_mcube_none;
uniform sampler2DShadow u_shadow_cmp_0;
uniform sampler2D u_shadow_raw_0;
#if SHADOW_FILTER_0 >= FILTER_VSM && SHADOW_CUBE_0
uniform samplerCube u_shadow_mcube_0;
#define u_shadow_moments_0 u_shadow_raw_0
#elif SHADOW_FILTER_0 >= FILTER_VSM
uniform sampler2D u_shadow_moments_0;
#define u_shadow_mcube_0 u_shadow_mcube_none
#else
#define u_shadow_moments_0 u_shadow_raw_0
#define u_shadow_mcube_0 u_shadow_mcube_none
#endif
#if SHADOW_BOUNDS_0
uniform sampler2D u_shadow_bounds_0;
#else
#define u_shadow_bounds_0 u_shadow_raw_0
#define SHADOW_BOUNDS_0 0
#endif
#if SHADOW_BACK_0
uniform sampler2DShadow u_shadow_bcmp_0;
uniform sampler2D u_shadow_braw_0;
#else
#define u_shadow_bcmp_0 u_shadow_cmp_0
#define u_shadow_braw_0 u_shadow_raw_0
#define SHADOW_BACK_0 0
#endif
#endif
#if SHADOW_SLOTS > 1
uniform sampler2DShadow u_shadow_cmp_1;
uniform sampler2D u_shadow_raw_1;
#if SHADOW_FILTER_1 >= FILTER_VSM && SHADOW_CUBE_1
uniform samplerCube u_shadow_mcube_1;
#define u_shadow_moments_1 u_shadow_raw_1
#elif SHADOW_FILTER_1 >= FILTER_VSM
uniform sampler2D u_shadow_moments_1;
#define u_shadow_mcube_1 u_shadow_mcube_none
#else
#define u_shadow_moments_1 u_shadow_raw_1
#define u_shadow_mcube_1 u_shadow_mcube_none
#endif
#if SHADOW_BOUNDS_1
uniform sampler2D u_shadow_bounds_1;
#else
#define u_shadow_bounds_1 u_shadow_raw_1
#define SHADOW_BOUNDS_1 0
#endif
#if SHADOW_BACK_1
uniform sampler2DShadow u_shadow_bcmp_1;
uniform sampler2D u_shadow_braw_1;
#else
#define u_shadow_bcmp_1 u_shadow_cmp_1
#define u_shadow_braw_1 u_shadow_raw_1
#define SHADOW_BACK_1 0
#endif
#endif
#if SHADOW_SLOTS > 2
uniform sampler2DShadow u_shadow_cmp_2;
uniform sampler2D u_shadow_raw_2;
#if SHADOW_FILTER_2 >= FILTER_VSM && SHADOW_CUBE_2
uniform samplerCube u_shadow_mcube_2;
#define u_shadow_moments_2 u_shadow_raw_2
#elif SHADOW_FILTER_2 >= FILTER_VSM
uniform sampler2D u_shadow_moments_2;
#define u_shadow_mcube_2 u_shadow_mcube_none
#else
#define u_shadow_moments_2 u_shadow_raw_2
#define u_shadow_mcube_2 u_shadow_mcube_none
#endif
#if SHADOW_BOUNDS_2
uniform sampler2D u_shadow_bounds_2;
#else
#define u_shadow_bounds_2 u_shadow_raw_2
#define SHADOW_BOUNDS_2 0
#endif
#if SHADOW_BACK_2
uniform sampler2DShadow u_shadow_bcmp_2;
uniform sampler2D u_shadow_braw_2;
#else
#define u_shadow_bcmp_2 u_shadow_cmp_2
#define u_shadow_braw_2 u_shadow_raw_2
#define SHADOW_BACK_2 0
#endif
#endif
#if SHADOW_SLOTS > 3
uniform sampler2DShadow u_shadow_cmp_3;
uniform sampler2D u_shadow_raw_3;
#if SHADOW_FILTER_3 >= FILTER_VSM && SHADOW_CUBE_3
uniform samplerCube u_shadow_mcube_3;
#define u_shadow_moments_3 u_shadow_raw_3
#elif SHADOW_FILTER_3 >= FILTER_VSM
uniform sampler2D u_shadow_moments_3;
#define u_shadow_mcube_3 u_shadow_mcube_none
#else
#define u_shadow_moments_3 u_shadow_raw_3
#define u_shadow_mcube_3 u_shadow_mcube_none
#endif
#if SHADOW_BOUNDS_3
uniform sampler2D u_shadow_bounds_3;
#else
#define u_shadow_bounds_3 u_shadow_raw_3
#define SHADOW_BOUNDS_3 0
#endif
#if SHADOW_BACK_3
uniform sampler2DShadow u_shadow_bcmp_3;
uniform sampler2D u_shadow_braw_3;
#else
#define u_shadow_bcmp_3 u_shadow_cmp_3
#define u_shadow_braw_3 u_shadow_raw_3
#define SHADOW_BACK_3 0
#endif
#endif

// the tap filters (pcf, pcss): stochastic taps
#define STOCHASTIC(kind) ((kind) == FILTER_PCF || (kind) == FILTER_PCSS)
// the filters that use the receiver's tangent plane (ShadowCoord.grad): the tap
// filters' compares (1: receiver_plane), the moment filters' reads (2:
// screen_plane, cheaper; each read compares against the plane at its offset)
#define RECEIVER_PLANE(kind) (STOCHASTIC(kind) ? 1 : (kind) == FILTER_HARD ? 0 : 2)

// the radius (world units, at the receiver) of the last PCF/PCSS kernel: the
// quad average of shadows/shadows.glsl is applied only to kernels wider than a pixel
float g_filter_world = 0.0;
// the world size of the fragment's pixel (shadows.glsl sets it before a lookup):
// a kernel narrower than about a pixel uses a fixed pattern, since turning it per
// pixel there is grain that neither the quad average nor a screen filter can
// remove (neighbouring pixels are beyond the kernel's reach)
float g_pixel_world = 1e30;
// the pixel's mean world size over the screen's two axes (the root mean square of
// the two derivatives' lengths): the screen-space blurs' reach on the surface,
// which is anisotropic where it is seen at a slant (pcss_blur)
float g_pixel_rms = 0.0;
// 0 where the light cannot reach the fragment (shadow_lookup): the filters' tap
// loops run no pass there (llvmpipe skips a loop that no pixel of a block enters)
int g_reach = 1;

// how much of the 2x2 quad average a stochastic filter's result takes
// (slot_result, shadows.glsl), for a kernel of radius px pixels: none up to 1.5
// pixels (it would widen a narrow penumbra and show its blocks), all from 3.5
float quad_share(float px) {
    return clamp((px - 1.5) * 0.5, 0.0, 1.0);
}

// 0 for a kernel of world radius r under ~0.75 pixel, 1 (turned, jittered per
// pixel) above 1.5 pixels
float tap_jitter(float r) {
    return clamp(r / g_pixel_world * (4.0 / 3.0) - 1.0, 0.0, 1.0);
}

// A 1 that the compiler cannot see: GL initializes every uniform to 0 and nothing
// sets this one. A loop over [0, RUNTIME_ONE) or [0, n * RUNTIME_ONE) stays a
// loop, which llvmpipe skips once no pixel of a block enters it; the body of a
// branch, a return, or a loop whose count the compiler can bound (a literal, or a
// select of 0 and 1, which it turns into a branch) it runs masked, whatever the
// pixels take (measured on Mesa 22.3's llvmpipe: a 16-fetch body costs the same
// under an if that no pixel takes, and 1/10 of it in such a loop).
uniform int u_never_set;
#define RUNTIME_ONE (1 - u_never_set)

// the golden angle's rotation: tap t + 1's direction is GOLDEN_TURN * tap t's (no
// sin/cos per tap, which llvmpipe pays dearly for)
const mat2 GOLDEN_TURN = mat2(-0.73736888, 0.67549029, -0.67549029, -0.73736888);

// Interleaved gradient noise (Jimenez 2014): a per-pixel rotation of the disk.
// u_noise_offset: shifts the per-pixel noise (0 in frames; benchmarks/soft_expectation.py
// averages renders over many offsets to measure a filter's expected value)
uniform vec2 u_noise_offset;
float shadow_noise() {
    vec2 p = gl_FragCoord.xy + u_noise_offset;
    return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}

// a second, decorrelated value per pixel (the same noise at a far offset)
float shadow_noise2() {
    vec2 p = gl_FragCoord.xy + vec2(47.0, 17.0) + u_noise_offset * 1.37;
    return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}

struct ShadowCoord {
    vec2 uv;       // atlas uv
    float depth;   // light depth of P in [0, 1]
    vec4 tile;     // atlas tile: offset xy, scale zw
    float z;       // linear light-space depth of P (world units)
    vec2 grad;     // d(depth) / d(uv) of the receiver's tangent plane (receiver_plane)
};

float linear_depth(int k, float d) {
    vec4 sz = u_shadow_size[k];
    if (u_shadow_light[k].w < 0.5) return sz.z + d * (sz.w - sz.z);      // orthographic
    float ndc = d * 2.0 - 1.0;
    return 2.0 * sz.z * sz.w / (sz.w + sz.z - ndc * (sz.w - sz.z));   // perspective
}

// the buffer depth of linear depth z (linear_depth's inverse)
float buffer_depth(int k, float z) {
    vec4 sz = u_shadow_size[k];
    if (u_shadow_light[k].w < 0.5) return (z - sz.z) / (sz.w - sz.z);
    float ndc = (sz.w + sz.z) / (sz.w - sz.z) - 2.0 * sz.w * sz.z / ((sz.w - sz.z) * z);
    return ndc * 0.5 + 0.5;
}

// The light-clip position of P after the normal offset
//   Po = P + N * normal_bias * texel(P) * max(sin(theta), 0.2)
// (texel(P): world size of a shadow-map texel at P; theta: angle between N and L).
// A point light's view of D = P - light: the atlas face that sees it (the major
// axis) and P's normalized device coordinates there (w = 1), in closed form. The
// faces follow GL's cube-map conventions (CUBE_FACES in maps.py: +x, -x, +y, -y,
// +z, -z, face f at tile (f % 3, f / 3) of the 3 x 2 atlas) and a 90-degree
// perspective with the slot's near and far; the same as u_shadow_matrix[6k + f],
// without fetching a matrix per fragment (a gather of 16 floats on llvmpipe).
vec4 cube_ndc(int k, vec3 D, out vec4 tile) {
    vec3 a = abs(D);
    int face;
    float ma;
    vec2 st;
    if (a.x >= a.y && a.x >= a.z) {
        face = D.x > 0.0 ? 0 : 1;
        ma = a.x;
        st = vec2(D.x > 0.0 ? -D.z : D.z, -D.y);
    } else if (a.y >= a.z) {
        face = D.y > 0.0 ? 2 : 3;
        ma = a.y;
        st = vec2(D.x, D.y > 0.0 ? D.z : -D.z);
    } else {
        face = D.z > 0.0 ? 4 : 5;
        ma = a.z;
        st = vec2(D.z > 0.0 ? D.x : -D.x, -D.y);
    }
    float n = u_shadow_size[k].z;
    float f = u_shadow_size[k].w;
    tile = vec4(float(face % 3) / 3.0, float(face / 3) / 2.0, 1.0 / 3.0, 0.5);
    return vec4(st / ma, (f + n) / (f - n) - 2.0 * f * n / ((f - n) * ma), 1.0);
}

// (atlas uv, buffer depth, no bias) of light-clip coordinate c in the view at `tile`
vec3 atlas_uvd(vec4 c, vec4 tile) {
    c.xyz /= c.w;
    return vec3(tile.xy + (c.xy * 0.5 + 0.5) * tile.zw, c.z * 0.5 + 0.5);
}

// atlas_uvd of a world point in slot k's view; the tile of a point light's face
// in `tile`
vec3 shadow_uvd(int k, int cube, vec3 X, out vec4 tile) {
    vec4 c;
    tile = vec4(0.0, 0.0, 1.0, 1.0);
    if (cube == 1) c = cube_ndc(k, X - u_shadow_light[k].xyz, tile);
    else c = u_shadow_matrix[CUBE_VIEWS * k] * vec4(X, 1.0);
    return atlas_uvd(c, tile);
}

// The receiver-plane depth (Isidoro, "Shadow Mapping: GPU-based Tips and
// Techniques", GDC 2006): the depth the buffer would hold on P's tangent plane,
// as a gradient in atlas uv. A filter tap at uv compares against
// depth + grad . (uv - P's uv): a plane's buffer depth is exactly affine in uv
// (1 / z is affine in a perspective view's uv, and the depth affine in 1 / z),
// so a flat receiver tilted in the light's view does not shadow itself under a
// wide kernel (with a constant compare depth, the half of the kernel where the
// floor is nearer than P counts as blockers: a fitted view's axis is tilted to
// the floor, and PCSS's penumbrae came out a third too dark). From two points of
// the plane `e` world units from Po; 0 where they fall on another cube face or
// the plane is seen edge-on.
vec2 receiver_plane(int k, int cube, vec3 Po, vec3 N, float e, ShadowCoord sc) {
    vec3 t1 = normalize(cross(N, abs(N.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 t2 = cross(N, t1);
    vec4 ta, tb;
    vec3 p0 = vec3(sc.uv, sc.z);
    vec3 a = shadow_uvd(k, cube, Po + t1 * e, ta) - p0;
    vec3 b = shadow_uvd(k, cube, Po + t2 * e, tb) - p0;
    float det = a.x * b.y - a.y * b.x;
    bool same = ta == sc.tile && tb == sc.tile;
    // edge-on (the plane spans less than 1/64 of e's texels in uv): no gradient
    float span = length(a.xy) + length(b.xy);
    if (!same || abs(det) < 1e-4 * span * span) return vec2(0.0);
    return vec2(b.y * a.z - a.y * b.z, a.x * b.z - b.x * a.z) / det;
}

// The receiver plane's gradient from the screen derivatives of P's shadow
// coordinate (the pixel's quad): cheaper than receiver_plane's two projections,
// rougher (a quad across a cube face's edge: none; face_plane below). Derivatives:
// shadow_lookup runs in uniform control flow (every slot, unconditionally).
vec2 screen_plane(ShadowCoord sc) {
    vec2 ux = dFdx(sc.uv), uy = dFdy(sc.uv);
    float zx = dFdx(sc.z), zy = dFdy(sc.z);
    float det = ux.x * uy.y - ux.y * uy.x;
    float span = length(ux) + length(uy);
    bool face = dFdx(sc.tile.xy) == vec2(0.0) && dFdy(sc.tile.xy) == vec2(0.0);
    if (!face || abs(det) < 1e-4 * span * span) return vec2(0.0);
    return vec2(zx * uy.y - ux.y * zy, ux.x * zy - uy.x * zx) / det;
}

// (atlas uv, buffer depth) of direction D from a point light in the face at
// `tile`, whichever face D's major axis picks (cube_ndc's projection for that face)
vec3 face_uvd(int k, vec3 D, vec4 tile) {
    int face = int(tile.x * 3.0 + 0.5) + 3 * int(tile.y * 2.0 + 0.5);
    float ma = face == 0 ? D.x : face == 1 ? -D.x : face == 2 ? D.y
             : face == 3 ? -D.y : face == 4 ? D.z : -D.z;
    vec2 st = face == 0 ? vec2(-D.z, -D.y) : face == 1 ? vec2(D.z, -D.y)
            : face == 2 ? vec2(D.x, D.z) : face == 3 ? vec2(D.x, -D.z)
            : face == 4 ? vec2(D.x, -D.y) : vec2(-D.x, -D.y);
    float n = u_shadow_size[k].z;
    float f = u_shadow_size[k].w;
    return atlas_uvd(vec4(st / ma, (f + n) / (f - n) - 2.0 * f * n / ((f - n) * ma), 1.0), tile);
}

// screen_plane for a point light's face: the quad's neighbours (D + dx, D + dy,
// D the direction of P from the light) projected into P's own face, so that a
// quad across two faces' edge has the plane too. screen_plane has none there,
// and the moment filters compared their reads against P's depth: a floor far
// from the light, at a grazing angle, shadowed itself along the faces' edges
// (thin grey lines on a lit floor once its moment depth was no longer clamped
// beyond the casters: techniques/shadows/moments.py).
vec2 face_plane(int k, vec3 D, vec3 dx, vec3 dy, ShadowCoord sc) {
    vec3 p0 = vec3(sc.uv, sc.z);
    vec3 a = face_uvd(k, D + dx, sc.tile) - p0;
    vec3 b = face_uvd(k, D + dy, sc.tile) - p0;
    float det = a.x * b.y - a.y * b.x;
    float span = length(a.xy) + length(b.xy);
    if (abs(det) < 1e-4 * span * span) return vec2(0.0);
    return vec2(a.z * b.y - a.y * b.z, a.x * b.z - b.x * a.z) / det;
}

ShadowCoord shadow_coord(int k, int cube, vec3 P, vec3 N_unnormalized, int plane) {
    float n_len = length(N_unnormalized);
    // N is the front face's geometric normal; a double-sided surface seen from its
    // back is offset to that side, the one the light must be on to light it (an
    // offset into the surface read its own depth: acne, which a slope-scaled
    // polygon offset in the shadow pass used to hide)
    float side = gl_FrontFacing ? 1.0 : -1.0;
    vec3 N = side * N_unnormalized / n_len;
    vec4 light = u_shadow_light[k];
    vec3 to_light = light.w > 0.5 ? light.xyz - P : light.xyz;
    float dist = light.w > 0.5 ? length(to_light) : 1.0;
    float ndl = dot(N, to_light) / max(length(to_light), 1e-20);
    float sin_t = sqrt(max(1.0 - ndl * ndl, 0.0));
    float offset = u_shadow_params[k].y * u_shadow_texel[k] * dist * max(sin_t, 0.2);
    vec4 c;
    ShadowCoord sc;
    sc.tile = vec4(0.0, 0.0, 1.0, 1.0);
    vec3 D = P + N * offset - light.xyz;   // a point light's: P's direction
    vec3 dDx = dFdx(D), dDy = dFdy(D);
    if (cube == 1) {
        c = cube_ndc(k, D, sc.tile);
    } else {
#ifndef SHADOW_FROM_WORLD
        c = v_shadow[k] + (side * offset / n_len) * v_shadow_n[k];
#endif
    }
    vec3 uvd = atlas_uvd(c, sc.tile);
    sc.uv = uvd.xy;
    sc.depth = uvd.z - u_shadow_params[k].x;
    sc.z = uvd.z;   // PCSS: made linear there (linear_depth)
    // the receiver plane, for RECEIVER_PLANE's filters (`plane` is a literal per
    // slot: no cost elsewhere)
    sc.grad = plane == 1 ? receiver_plane(k, cube, P + N * offset, N,
                                          offset + u_shadow_texel[k] * dist * 4.0, sc)
            : plane == 2 ? (cube == 1 ? face_plane(k, D, dDx, dDy, sc) : screen_plane(sc))
            : vec2(0.0);
    return sc;
}

// keep filter taps inside the view's atlas tile (half a texel in)
vec2 clamp_tile(vec2 uv, vec4 tile, vec2 texel) {
    return clamp(uv, tile.xy + 0.5 * texel, tile.xy + tile.zw - 0.5 * texel);
}

// a depth tap's uv: inside a point light's atlas tile (a neighbouring tile is
// another view); a one-view buffer's taps may leave it, where its samplers'
// border reads depth 1, unshadowed (maps.py: the view is fitted to the casters,
// so nothing casts out there; clamped, a tap would repeat the edge's texel, a
// floor nearer than P on one side, far from the tap: a false blocker)
vec2 depth_tap(vec2 uv, vec4 tile, vec2 texel) {
    return tile.z < 1.0 ? clamp_tile(uv, tile, texel) : uv;
}

// The width (uv of the atlas) of the cone from a receiver at linear depth zr to the
// light's disc, at linear depth z: where blockers at z must lie to shadow it
float light_cone(int k, float zr, float z, vec4 tile) {
    float size = u_shadow_size[k].y;
    return (u_shadow_light[k].w > 0.5 ? size * (zr - z) / (zr * z) : size * (zr - z)) * tile.z;
}

// Decided from the slot's depth-bounds pyramid (techniques/shadows/bounds.py: its
// level L texel holds the (min, max) depth of a region that reaches at least
// 2^(L+1) buffer texels around any point inside it), without the filter's taps:
//   1. the level that covers `reach` (buffer texels: the filter's whole region):
//      if none of its texels is nearer than P, lit. Else its nearest texel
//      bounds the blockers' depth, and the light's cone from P at that depth is
//      the most a blocker can reach (and PCSS's kernel can spread; plus
//      `margin` texels, the moment prefilter's reach): the level covering that
//      is the region of the tests below;
//   2. the umbra (0) if every texel there is nearer than P;
//   3. lit (1) if no texel there could shadow P: a bilinear compare at P is fully
//      lit (the texels within a texel), and each ring out to the region's level
//      holds none nearer than the depth a texel that far out must have to lie
//      in P's cone. That depth, in the buffer's own depth (affine in 1 / z for a
//      perspective view, in z for an orthographic one), falls off linearly with
//      the distance rho: d_P - rho * slope. The rings are levels 0, RING_STEP, 2
//      RING_STEP, ..., each tested against the depth at the reach of the one
//      before (the compare's: 1 texel). A receiver tilted by less than the
//      cone's slope / (3 * 2^(RING_STEP + 1)) passes; nearer texels within the
//      compare's texel and 1.5 texels of P (PCSS counts any nearer texel there)
//      are not looked for: a contact shadow that thin is left to the compare.
//   -1 where the filter must look.
#define RING_STEP 2
float bounds_decide(sampler2D b, sampler2DShadow cmp, int k, ShadowCoord sc, float zr,
                    float reach, float margin, out float cone_uv) {
    cone_uv = 1e30;
    ivec2 s0 = textureSize(b, 0);
    ivec2 buffer = textureSize(cmp, 0);
    float texel = 1.0 / float(buffer.x);   // a buffer texel, in uv of the atlas
    // the top level, floor(log2(largest side)), in integers (log2 of 2047 rounds up)
    int side = max(s0.x, s0.y);
    int top = int(log2(float(side)));
    top -= (side >> top) == 0 ? 1 : 0;
    top += (side >> (top + 1)) > 0 ? 1 : 0;
    // P's level-0 texel: its buffer texel halved (level 0 is half the buffer, the
    // last texel of an odd side holding the leftover row or column)
    ivec2 p0 = min(ivec2(clamp(sc.uv, 0.0, 1.0) * vec2(buffer)) >> 1, s0 - 1);
    // the level whose texels reach r buffer texels: 2^(L+1) >= r
    int outer = clamp(int(ceil(log2(max(reach, 2.0)))) - 1, 0, top);
    vec2 d = texelFetch(b, min(p0 >> outer, max(s0 >> outer, 1) - 1), outer).rg;
    if (d.x >= sc.depth) return 1.0;
    cone_uv = light_cone(k, zr, linear_depth(k, d.x), sc.tile);
    float cone = cone_uv / texel;
    int region = clamp(int(ceil(log2(max(cone, 1.5) + 1.0 + margin))) - 1, 0, outer);
    vec4 sz = u_shadow_size[k];
    float s = sz.y * sc.tile.z;   // the light's size in uv of the atlas (x depth)
    float slope = (u_shadow_light[k].w > 0.5 ? sz.z * sz.w / (sz.w - sz.z) : 1.0 / (sz.w - sz.z))
                  * texel / s;     // depth per buffer texel of rho
    // one pass per ring: a loop whose passes each pixel counts for itself (llvmpipe
    // runs a block's passes while any of its pixels needs one; do-while: no last
    // pass that only fails the test)
    bool clear = texture(cmp, vec3(sc.uv, sc.depth)) >= 1.0;
    bool umbra = false;
    int rings = (region + RING_STEP - 1) / RING_STEP + 1;   // levels 0 .. region
    int r = 0;
    do {
        int level = min(r * RING_STEP, region);
        d = texelFetch(b, min(p0 >> level, max(s0 >> level, 1) - 1), level).rg;
        float inner = r == 0 ? 1.0 : exp2(float((r - 1) * RING_STEP + 1));   // texels
        float thr = min(sc.depth, sc.z - slope * inner);
        clear = clear && d.x >= thr;
        umbra = level == region && d.y < sc.depth;
    } while (++r < rings);
    // the region's nearest texel bounds the blockers' cone more tightly
    cone_uv = min(cone_uv, light_cone(k, zr, linear_depth(k, d.x), sc.tile));
    return umbra ? 0.0 : clear ? 1.0 : -1.0;
}

float shadow_pcf(sampler2DShadow cmp, ShadowCoord sc, float radius_texels, int taps,
                 float jitter, bool fixed_radius, float solid, bool sliced, float slice) {
    vec2 texel = 1.0 / vec2(textureSize(cmp, 0));
    float a = 6.2831853 * shadow_noise() * jitter;
    float j = mix(0.5, shadow_noise2(), jitter);
    // taps in proportion to the kernel's area on screen, all of them from a radius
    // of half a pixel up: a kernel well inside a pixel needs a few bilinear
    // compares (fewer from larger radii show in one-pixel penumbrae: measured);
    // and for pcf's fixed kernel, no more than bilinear compares 1.5 texels apart
    // to cover the disc (each covers 2 x 2 texels): a radius of 2 texels takes 6
    // (pcss keeps every tap: its small kernels are the contact shadows, which
    // lose accuracy with fewer: measured on the soft-shadow family)
    float px = g_filter_world / g_pixel_world;
    float need = float(taps) * px * px * 4.0;
    if (fixed_radius) need = min(need, 1.3962634 * radius_texels * radius_texels);
    int n = clamp(int(ceil(need)), min(4, taps), taps);
    // a pcss kernel within two pixels but many texels wide (a sharp penumbra in a
    // fine buffer): its fixed pattern (below a pixel) quantizes the edge's position
    // to 1 / n of the kernel, and its turned taps' noise (up to two pixels) is left
    // to a screen filter whose blur there is under about half a pixel (pcss_blur);
    // both show as grain along penumbrae a few pixels wide: twice `taps` (at most
    // MAX_TAPS) whatever the kernel's area (the soft-shadow family's grain: a sun
    // over a pole 0.026 -> 0.019, a directional light over a floating caster 0.024
    // -> 0.017, against twice the area's taps below one pixel; the reference
    // scene's frame unchanged within the noise)
    if (!fixed_radius && px < 2.0 && radius_texels > 4.0) n = min(2 * taps, MAX_TAPS);
    n *= g_reach;
    float sum = 0.0;
    vec2 dir = vec2(cos(a), sin(a));
    for (int t = 0; t < n; ++t) {
        // tap t is uniform over the ring sqrt(t/n) .. sqrt((t+1)/n) at an angle
        // turned by the golden angle: over the pixels' jitter (j) and rotation
        // (a) the taps cover the whole disc evenly, so the expected value is the
        // disc's exact average (a Poisson set's outer rim is never reached).
        // The taps past the share `solid` lie on the rim (pcss_kernel).
        float rho = sqrt(min((float(t) + j) / (float(n) * solid), 1.0));
        vec2 uv = depth_tap(sc.uv + dir * (rho * radius_texels) * texel, sc.tile, texel);
        float lit = texture(cmp, vec3(uv, sc.depth + dot(sc.grad, uv - sc.uv)));
        // sliced: only the texels at `slice` or deeper block (shadow_pcss, step 4):
        // lit below `slice` or at the receiver's depth and beyond
        if (sliced) lit = 1.0 - max(texture(cmp, vec3(uv, slice)) - lit, 0.0);
        sum += lit;
        dir = GOLDEN_TURN * dir;
    }
    return sum / float(max(n, 1));
}

// The blurs that follow PCSS's taps, as a variance per axis in pixels^2: the 2x2
// quad average (shadows.glsl, where the kernel is wider than 1.5 pixels: 1/4) and,
// in the screen filter's pre-pass (filtered.py), its Gaussian of sigma
// min(SOFT_SIGMA_SCALE * px, SOFT_SIGMA_MAX) (none below about 0.4 pixel: its taps
// are whole pixels). pcss_kernel shapes the taps so that with the blurs on top
// the penumbra has the light disc's profile.
float pcss_blur(float px) {
    float v = 0.25 * quad_share(px);
#ifdef SOFT_VIS_OUTPUT
    float s = min(SOFT_SIGMA_SCALE * px, SOFT_SIGMA_MAX);
    v += s * s * clamp((s - 0.3) * 5.0, 0.0, 1.0);
#endif
    return v;
}

// The PCF kernel whose blur by a Gaussian of sigma t (in units of the penumbra's
// radius R) has the straight-edge profile of a disc of radius R (the light's):
// (radius / R, the share of taps filling the disc; the rest lie on its rim), at
// t = 0, 0.05, ..., 0.5. Fitted numerically: mean |dV| over the penumbra 0.0002-
// 0.003 for t <= 0.3 (0.002-0.016 for the disc narrowed to R's variance, sqrt(R^2 -
// 4 sigma^2), which has the spread but is steeper in the middle: too dark on the
// umbra's side, too bright on the lit side), 0.005-0.010 beyond (0.019-0.029).
const float PCSS_RADIUS[11] = float[11](1.0, 0.957, 0.914, 0.868, 0.810, 0.734, 0.625,
                                        0.588, 0.556, 0.518, 0.470);
const float PCSS_SOLID[11] = float[11](1.0, 0.918, 0.836, 0.754, 0.641, 0.465, 0.106,
                                       0.0, 0.0, 0.0, 0.0);
vec2 pcss_kernel(float t) {
    float f = clamp(t * 20.0, 0.0, 9.999);
    int i = int(f);
    f -= float(i);
    return vec2(mix(PCSS_RADIUS[i], PCSS_RADIUS[i + 1], f),
                max(mix(PCSS_SOLID[i], PCSS_SOLID[i + 1], f), 1e-3));
}

// where the slice of shadow_pcss's step 4 begins, from the blocker found (0) to
// the back face behind it (1): measured on the soft family and a family of
// floating slabs, 0.5 / 0.6 / 0.7: the worst bleed of the slabs 0.007 / 0.002 /
// 0.002, the soft family's worst grain 0.019 at each (0.021 / 0.022 / 0.023 with
// the slope-scaled polygon offset pcss no longer takes, maps.SLOPE_BIAS); 1 is no
// slice (bleed 0.052 as without it)
#define BACK_SLICE 0.6
// blocker-search passes at most (shadow_pcss)
#ifndef SEARCH_PASSES
#define SEARCH_PASSES 3
#endif
// Light size as seen from the shadow map, for PCSS (u_shadow_size.y):
// orthographic: tan(angle / 2) in world units per unit depth, divided by the
// view width (uv per world unit); perspective: light radius / view width at unit
// distance (uv * distance per world unit).
float shadow_pcss(sampler2DShadow cmp, sampler2D raw, sampler2D bnd, int has_bounds,
                  sampler2DShadow bcmp, sampler2D braw, int has_back, int k,
                  ShadowCoord sc, int taps) {
    vec2 texel = 1.0 / vec2(textureSize(cmp, 0));
    bool persp = u_shadow_light[k].w > 0.5;
    float zr = linear_depth(k, sc.z);
    // 1. blocker search. A texel blocks P only if it lies inside the cone from P to
    // the light's disc at its own depth: that cone is widest at the near plane
    // (the search radius) and a texel or two wide for a blocker touching P. Taps
    // at log-spaced radii (from one texel to the search radius, golden-angle
    // turns) find contact blockers and distant ones alike; uniform taps over the
    // near-plane disc miss the small cones of nearby blockers. The blocker depth
    // is the farthest from the light (the nearest to P) of the taps that count,
    // not their average (Fernando's): with the cone test every tap that counts
    // does hide part of the light, and the average of a curved caster's depths
    // widened penumbrae into the umbra (measured on the soft-shadow family:
    // worst pen_mae 0.048 -> 0.036, median 0.028 -> 0.026).
    float search = clamp(light_cone(k, zr, u_shadow_size[k].z, sc.tile), 1.5 * texel.x,
                         0.25 * sc.tile.z);
    // 0. lit or umbra from the depth bounds of the search region: no taps (an early
    // return skips the tap loops once a whole block of pixels has returned)
    if (has_bounds == 1) {
        float cone_max;
        float decided = bounds_decide(bnd, cmp, k, sc, zr, search / texel.x + 1.0, 0.0, cone_max);
        if (decided >= 0.0) return decided;
        // no blocker can count beyond the cone of the region's nearest texel: the
        // taps go where they can find one
        search = clamp(cone_max + texel.x, 1.5 * texel.x, search);
    }
    float rmin = min(1.0 * texel.x, search);
    float ratio = search / rmin;
    float a0 = 6.2831853 * shadow_noise();
    float zb = 0.0;   // the farthest counted blocker's linear depth; 0: none
    vec2 uvb = sc.uv;  // the farthest counted blocker's texel
    float grow = pow(ratio, 1.0 / float(taps));   // radius ratio of successive taps
    // Up to SEARCH_PASSES passes of taps, the later ones only where the earlier
    // found no blocker though the bounds could not rule one out: the outer
    // penumbra, where a blocker's edge lies just inside P's cone, a sliver of the
    // search disc that one set of turned taps misses at random (the outer third
    // of penumbrae came out lit, stippled). Each pass is the set turned by a
    // fraction of the golden angle; the first at log-spaced radii, the later ones
    // evenly over the disc's area (a sliver at the rim is a share of the area),
    // each moved by a fraction of a step. A do-while on a runtime condition: llvmpipe
    // runs a later pass only for the blocks where some pixel needs it.
    int pass = 0;
    do {
        float f = float(pass) / float(SEARCH_PASSES);
        float a = a0 + 2.3999632 * f;
        vec2 dir = vec2(cos(a), sin(a));
        bool even = pass > 0;
        float rho = even ? search * sqrt((0.5 + f) / float(taps)) : rmin * pow(grow, 0.5 + f);
        for (int t = 0; t < taps; ++t) {
            vec2 uv = depth_tap(sc.uv + rho * dir, sc.tile, texel);
            float d = textureLod(raw, uv, 0.0).r;
            float zt = linear_depth(k, d);
            // an ideal (zero-size) light: a hard shadow
            float cone = max(light_cone(k, zr, zt, sc.tile), 1.5 * texel.x);
            float dr = sc.depth + dot(sc.grad, uv - sc.uv);
            if (d < dr && rho <= cone) {
                if (zt > zb) uvb = uv;
                zb = max(zb, zt);
            }
            rho = even ? search * sqrt((float(t) + 1.5 + f) / float(taps)) : rho * grow;
            dir = GOLDEN_TURN * dir;
        }
    } while (zb == 0.0 && ++pass < SEARCH_PASSES * RUNTIME_ONE);
    if (zb == 0.0) return 1.0;
    // 2. penumbra width from similar triangles: the light's cone at the blocker
    float radius = max(light_cone(k, zr, zb, sc.tile) / texel.x, 0.5);
    // 3. PCF of that width, shaped for the blurs that follow it (pcss_blur, pcss_kernel)
    radius = min(radius, 256.0);
    g_filter_world = radius * u_shadow_texel[k] * (persp ? zr : 1.0);
    float px = g_filter_world / g_pixel_world;   // the kernel's radius in pixels
    float blur = pcss_blur(px) * g_pixel_rms * g_pixel_rms;   // world units^2
    vec2 shape = pcss_kernel(sqrt(blur) / max(g_filter_world, 1e-30));
    float v = shadow_pcf(cmp, sc, radius * shape.x, taps, tap_jitter(g_filter_world), false,
                         shape.y, false, 0.0);
    // 4. the caster's far part (SHADOW_BACK_k: a second buffer of the casters' back
    // faces). One depth layer holds a thick caster's near side only: a box's top
    // where the light sees it, not the lower edge, which casts the inner edge of
    // the penumbra where the light's disc reaches past the box's side (the light's
    // centre over the box, its rim beyond it). PCSS of the top alone puts the
    // umbra's edge too far in, and lights part of the umbra (the soft family's
    // floating box under a point light: 2 % of its umbra above 0.2; a family of
    // slabs, family.slab_family: up to 12 %). The part of the caster deeper than
    // a depth zs (from the light) hides no more of the light than the whole
    // caster: its visibility, PCSS of a blocker at zs over the back faces deeper
    // than zs, bounds P's from above, and the result is the smaller of the two.
    // zs is BACK_SLICE of the way from the blocker found to the back face behind
    // it (read at the blocker's texel). Only where the whole caster's result is
    // below 0.6 (above it the slice changed nothing: the slabs were pixel-
    // identical with the limit at 1) and the slice's kernel is narrower; its taps
    // are a loop that a block of pixels skips when none of them needs it.
    if (has_back == 1) {
        float db = textureLod(braw, uvb, 0.0).r;
        float zbb = db < sc.depth + dot(sc.grad, uvb - sc.uv) ? linear_depth(k, db) : 0.0;
        float zs = zbb > zb ? mix(zb, zbb, BACK_SLICE) : zb;
        float rs = max(light_cone(k, zr, zs, sc.tile) / texel.x, 0.5);
        int reach = g_reach;
        g_reach = zbb > zb && rs < radius * 0.9 && v < 0.6 ? reach : 0;
        float fw = g_filter_world;
        g_filter_world = rs * u_shadow_texel[k] * (persp ? zr : 1.0);
        float pxs = g_filter_world / g_pixel_world;
        float blurs = pcss_blur(pxs) * g_pixel_rms * g_pixel_rms;
        vec2 shs = pcss_kernel(sqrt(blurs) / max(g_filter_world, 1e-30));
        float vs = shadow_pcf(bcmp, sc, rs * shs.x, taps, tap_jitter(g_filter_world), false,
                              shs.y, true, buffer_depth(k, zs));
        if (g_reach == 1) v = min(v, vs);
        g_reach = reach;
        g_filter_world = fw;
    }
    return v;
}

#include "shadows/moments.glsl"

float shadow_lookup(sampler2DShadow cmp, sampler2D raw, sampler2D mom, samplerCube mcube,
                    sampler2D bnd, int has_bounds, sampler2DShadow bcmp, sampler2D braw,
                    int has_back, int k, int kind, int cube, int i, vec3 P,
                    vec3 N) {
    // Where light i cannot reach P, no lookup: behind the surface's plane (the
    // geometric normal: the light is behind the surface, visibility 0) or outside
    // its spot cone (it adds nothing, visibility 1). The lookup is the body of a
    // loop of at most one pass: llvmpipe runs both sides of a branch, but skips a
    // loop that no pixel of a block enters.
    vec4 lp = u_light_position[i];
    // a double-sided surface's back face is lit from its own side (N is the
    // front's geometric normal; material.glsl flips the shading normal alike)
    bool front = dot(gl_FrontFacing ? N : -N, lp.xyz - P * lp.w) > 0.0;
    float v = front ? 1.0 : 0.0;
    int run = front && light_in_cone(i, P) ? 1 : 0;
    ShadowCoord sc = shadow_coord(k, cube, P, N, RECEIVER_PLANE(kind));
    // outside a one-view buffer (a directional view fitted to the casters): lit
    vec2 inside = step(vec2(0.0), sc.uv) * step(sc.uv, vec2(1.0));
    if (cube == 0 && inside.x * inside.y == 0.0) run = 0;
    g_reach = run;
    int taps = int(u_shadow_params[k].w);
    g_filter_world = 0.0;
    if (kind == FILTER_PCF) {
        float zr = u_shadow_light[k].w > 0.5 ? linear_depth(k, sc.z) : 1.0;
        g_filter_world = u_shadow_size[k].x * u_shadow_texel[k] * zr;
    }
    // hard: the lecture's test, one texel d[i][j] against P's depth D (in shadow
    // where d < D): a nearest fetch, 0 or 1. A bilinear compare (the comparing
    // sampler's) blends four tests and costs more on llvmpipe (the reference
    // scene's frame 1.44-1.47x of no shadows, 1.39-1.41x with this); its softer
    // stair steps are pcf's job.
    float f = kind == FILTER_HARD ? step(sc.depth, textureLod(raw, sc.uv, 0.0).r)
            : kind == FILTER_PCF ? shadow_pcf(cmp, sc, u_shadow_size[k].x, taps,
                                              tap_jitter(g_filter_world), true, 1.0, false,
                                              0.0)
            : kind == FILTER_PCSS ? shadow_pcss(cmp, raw, bnd, has_bounds, bcmp, braw, has_back, k, sc,
                                                taps)
            : shadow_moments(mom, mcube, bnd, cmp, has_bounds, braw, has_back, k, kind, cube, sc);
    if (run == 1) v = sc.depth >= 1.0 ? 1.0 : f;   // beyond the light's far plane: unshadowed
    return v;
}

// slot k's visibility in this pass: the screen filter's result for a light it
// filters (SHADOW_SOFT_k = soft >= 0), nothing in the filter's pre-pass for one it
// does not, else the lookup. soft, like kind, is a literal constant per slot, so
// the branches fold at compile time.
float shadow_slot(sampler2DShadow cmp, sampler2D raw, sampler2D mom, samplerCube mcube,
                  sampler2D bnd, int has_bounds, sampler2DShadow bcmp, sampler2D braw,
                  int has_back, int k, int kind, int cube, int soft, int i,
                  vec3 P, vec3 N) {
#ifdef READ_SOFT_VIS
    if (soft >= 0) return texelFetch(u_soft_vis, ivec2(gl_FragCoord.xy), 0)[soft];
#endif
#ifdef SOFT_VIS_OUTPUT
    if (soft < 0) return 1.0;
#endif
    return shadow_lookup(cmp, raw, mom, mcube, bnd, has_bounds, bcmp, braw, has_back, k, kind,
                         cube, i, P, N);
}

// Every slot's visibility, handed to slot_result(i, v, pixel, stochastic) (shadows.glsl)
// for its light i = SHADOW_LIGHT_k (the light's index in lights.glsl). The slots
// are literal, not a runtime index: llvmpipe runs every branch, so a loop over
// lights that picked its slot at run time would run every slot's lookup for
// every light.
#ifndef SHADOW_FROM_WORLD
void slot_result(int i, float v, float pixel, bool stochastic);

// slot k's lookup handed to slot_result: one literal slot (## pastes k into the
// slot's sampler and define names)
#define SHADOW_MAP_SLOT(k) g_filter_world = 0.0; slot_result(SHADOW_LIGHT_##k, shadow_slot(u_shadow_cmp_##k, u_shadow_raw_##k, u_shadow_moments_##k, u_shadow_mcube_##k, u_shadow_bounds_##k, SHADOW_BOUNDS_##k, u_shadow_bcmp_##k, u_shadow_braw_##k, SHADOW_BACK_##k, k, SHADOW_FILTER_##k, SHADOW_CUBE_##k, SHADOW_SOFT_##k, SHADOW_LIGHT_##k, P, N), pixel, STOCHASTIC(SHADOW_FILTER_##k));

void shadow_map_slots(vec3 P, vec3 N, float pixel) {
    g_pixel_world = pixel;
#if SHADOW_SLOTS > 0
    SHADOW_MAP_SLOT(0)
#endif
#if SHADOW_SLOTS > 1
    SHADOW_MAP_SLOT(1)
#endif
#if SHADOW_SLOTS > 2
    SHADOW_MAP_SLOT(2)
#endif
#if SHADOW_SLOTS > 3
    SHADOW_MAP_SLOT(3)
#endif
}
#endif

// The volumetric march's lookup (volumetric.frag, compiled with
// SHADOW_FROM_WORLD): slot k's visibility at a point P of the medium, no normal
// offset. c: P's light-clip coordinate for one-view slots (the march steps it
// linearly along the ray instead of multiplying a matrix per step); point
// lights pick their face from P. One nearest depth test: the jitter and the
// low-resolution march smooth the shafts' edges, at a quarter of the cost of a
// bilinear compare. Outside the buffer's view, unshadowed.
float shadow_march_lookup(sampler2D raw, int k, int cube, vec3 P, vec4 c) {
    vec4 tile = vec4(0.0, 0.0, 1.0, 1.0);
    if (cube == 1) c = cube_ndc(k, P - u_shadow_light[k].xyz, tile);
    if (c.w <= 0.0) return 1.0;   // behind the light's view
    c.xyz /= c.w;
    vec2 uv = c.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || c.z >= 1.0) return 1.0;
    float depth = c.z * 0.5 + 0.5 - u_shadow_params[k].x;
    return textureLod(raw, tile.xy + uv * tile.zw, 0.0).r >= depth ? 1.0 : 0.0;
}

// The march's visibility of every slot's light at P (the ray at t; c0 + t cd its
// light-clip coordinate per slot) into vis[SHADOW_LIGHT_k]; literal slots, as
// in shadow_map_slots.
#ifdef SHADOW_FROM_WORLD
void shadow_march_slots(vec3 P, float t, vec4 c0[SHADOW_SLOTS], vec4 cd[SHADOW_SLOTS],
                        inout float vis[NUM_LIGHTS]) {
#if SHADOW_SLOTS > 0
    vis[SHADOW_LIGHT_0] = shadow_march_lookup(u_shadow_raw_0, 0, SHADOW_CUBE_0, P, c0[0] + t * cd[0]);
#endif
#if SHADOW_SLOTS > 1
    vis[SHADOW_LIGHT_1] = shadow_march_lookup(u_shadow_raw_1, 1, SHADOW_CUBE_1, P, c0[1] + t * cd[1]);
#endif
#if SHADOW_SLOTS > 2
    vis[SHADOW_LIGHT_2] = shadow_march_lookup(u_shadow_raw_2, 2, SHADOW_CUBE_2, P, c0[2] + t * cd[2]);
#endif
#if SHADOW_SLOTS > 3
    vis[SHADOW_LIGHT_3] = shadow_march_lookup(u_shadow_raw_3, 3, SHADOW_CUBE_3, P, c0[3] + t * cd[3]);
#endif
}
#endif
