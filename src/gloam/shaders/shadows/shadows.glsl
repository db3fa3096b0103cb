// shadows/shadows.glsl -- the `visibility` plug: light_visibility(i, P, N), the
// visibility of light i from P in [0, 1]. N is the interpolated geometric normal
// (world, not normalized: the shadow buffer's normal offset divides by its length).
//   u_light_shadow_slot[i] >= 0: shadow-buffer slot (shadows/shadow_map.glsl; the
//       lookups run per literal slot, for light SHADOW_LIGHT_k: shadow_map_slots)
//   u_light_shadow_slot[i] <= SHADOW_SLOT_SCREEN: screen visibility channel
//       SHADOW_SLOT_SCREEN - slot (planar or ray-traced: shadows/screen_visibility.glsl)
//   u_light_shadow_slot[i] == SHADOW_SLOT_NONE: no shadow
// Objects without OBJECT_RECEIVE_SHADOWS see every light (core/object.glsl).
//
// The visibilities are computed once per fragment, before shading, by the
// `surface` hook shadow_surface() (in uniform control flow): the stochastic
// filters (PCF and PCSS: taps turned per pixel) are averaged over the 2x2 pixel
// quad through fine derivatives, four times the taps for no extra fetch, which
// smooths their grain (the quad's other pixels are the same surface: helper
// invocations extend it, they never read another object). Only where the
// filter kernel is wider than a pixel or two: a 2x2 average would widen a
// narrow penumbra and show its blocks.
//
// A light filtered in screen space (techniques/shadows/filtered.py) is computed
// here in the filter's pre-pass (SOFT_VIS_OUTPUT), which writes it with its
// kernel's size in pixels (g_light_px); the passes after it (USE_SOFT_VIS) read
// the filtered value instead (shadow_map.glsl, SHADOW_SOFT_k), with no kernel
// (g_filter_world 0), so no quad average.
#ifdef USE_SHADOW_MAPS
#include "shadows/shadow_map.glsl"
#endif
#ifdef USE_SCREEN_VISIBILITY
#include "shadows/screen_visibility.glsl"
#endif

#extension GL_ARB_derivative_control : enable
uniform int u_light_shadow_slot[NUM_LIGHTS];
float g_light_vis[NUM_LIGHTS];
float g_light_px[NUM_LIGHTS];   // the filter kernel's radius in pixels


// v averaged with its three neighbours in the 2x2 pixel quad (fine derivatives:
// dFdxFine(v) = v(right column) - v(left column) of the pixel's quad row)
float quad_average(float v) {
#ifdef GL_ARB_derivative_control
    float sx = (int(gl_FragCoord.x) & 1) == 0 ? 1.0 : -1.0;
    float sy = (int(gl_FragCoord.y) & 1) == 0 ? 1.0 : -1.0;
    float vx = v + sx * dFdxFine(v);
    float vy = v + sy * dFdyFine(v);
    float vxy = vx + sy * dFdyFine(vx);
    return 0.25 * (v + vx + vy + vxy);
#else
    return v;   // coarse derivatives only: no quad average
#endif
}

// light i's visibility v from its shadow buffer, with the quad average where
// its kernel (g_filter_world) is wider than a pixel or two, for a stochastic
// filter (pcf, pcss: a literal per slot, so other filters carry no derivatives);
// called for every slot by shadow_map_slots (shadow_map.glsl)
#ifdef USE_SHADOW_MAPS
void slot_result(int i, float v, float pixel, bool stochastic) {
    if (stochastic) {   // compile-time
        float q = quad_average(v);   // every pixel of the quad runs it: uniform
        float ratio = g_filter_world / max(pixel, 1e-20);
        float wide = quad_share(ratio);
        g_light_px[i] = ratio;
        v = mix(v, q, wide);
    }
    if (object_flag(OBJECT_RECEIVE_SHADOWS)) g_light_vis[i] = v;
}
#endif

void shadow_surface(Surface s, vec3 P) {
#ifdef GL_ARB_derivative_control
    float lx = length(dFdxFine(P));
    float ly = length(dFdyFine(P));
    float pixel = max(lx, ly);   // world size of a pixel
#ifdef USE_SHADOW_MAPS
    g_pixel_rms = sqrt(0.5 * (lx * lx + ly * ly));
#endif
#else
    float pixel = 1e30;
#endif
    bool receive = object_flag(OBJECT_RECEIVE_SHADOWS);
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        g_light_vis[i] = 1.0;
        g_light_px[i] = 0.0;
#ifdef USE_SCREEN_VISIBILITY
        int k = u_light_shadow_slot[i];
        if (receive && k <= SHADOW_SLOT_SCREEN) g_light_vis[i] = screen_visibility(SHADOW_SLOT_SCREEN - k);
#endif
    }
#ifdef USE_SHADOW_MAPS
    shadow_map_slots(P, s.geometric, pixel);
#endif
}

float light_visibility(int i, vec3 P, vec3 N) {
    return g_light_vis[i];
}
