// shadows.glsl -- light_visibility(i, P, N): visibility of light i from P, in
// [0, 1]; the plug point of the shadow techniques.
//   u_light_shadow_slot[i] >= 0: shadow-buffer slot (shadow_map.glsl)
//   u_light_shadow_slot[i] <= -2: screen visibility channel -slot - 2
//                                 (planar or ray-traced: screen_visibility.glsl)
//   u_light_shadow_slot[i] == -1: no shadow
// Objects with receive_shadows = false see every light (u_receive_shadows).
uniform bool u_receive_shadows;
#ifdef USE_SHADOW_MAPS
#include "shadow_map.glsl"
#endif
#ifdef USE_SCREEN_VISIBILITY
#include "screen_visibility.glsl"
#endif

#if defined(USE_SHADOW_MAPS) || defined(USE_SCREEN_VISIBILITY)
uniform int u_light_shadow_slot[NUM_LIGHTS];

float light_visibility(int i, vec3 P, vec3 N) {
    int k = u_light_shadow_slot[i];
    if (k == -1 || !u_receive_shadows) return 1.0;
#ifdef USE_SCREEN_VISIBILITY
    if (k <= -2) return screen_visibility(-k - 2);
#endif
#ifdef USE_SHADOW_MAPS
    return shadow_map_visibility(k, P, v_normal);  // the geometric normal: offset
#else
    return 1.0;
#endif
}
#else
float light_visibility(int i, vec3 P, vec3 N) {
    return 1.0;
}
#endif
