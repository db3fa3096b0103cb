// shadows/shadows.glsl -- the `visibility` plug: light_visibility(i, P, N), the
// visibility of light i from P in [0, 1]. N is the interpolated geometric normal
// (world, not normalized: the shadow buffer's normal offset divides by its length).
//   u_light_shadow_slot[i] >= 0: shadow-buffer slot (shadows/shadow_map.glsl)
//   u_light_shadow_slot[i] <= SHADOW_SLOT_SCREEN: screen visibility channel
//       SHADOW_SLOT_SCREEN - slot (planar or ray-traced: shadows/screen_visibility.glsl)
//   u_light_shadow_slot[i] == SHADOW_SLOT_NONE: no shadow
// Objects without OBJECT_RECEIVE_SHADOWS see every light (core/object.glsl).
#ifdef USE_SHADOW_MAPS
#include "shadows/shadow_map.glsl"
#endif
#ifdef USE_SCREEN_VISIBILITY
#include "shadows/screen_visibility.glsl"
#endif

uniform int u_light_shadow_slot[NUM_LIGHTS];

float light_visibility(int i, vec3 P, vec3 N) {
    int k = u_light_shadow_slot[i];
    if (k == SHADOW_SLOT_NONE || !object_flag(OBJECT_RECEIVE_SHADOWS)) return 1.0;
#ifdef USE_SCREEN_VISIBILITY
    if (k <= SHADOW_SLOT_SCREEN) return screen_visibility(SHADOW_SLOT_SCREEN - k);
#endif
#ifdef USE_SHADOW_MAPS
    return shadow_map_visibility(k, P, N);
#else
    return 1.0;
#endif
}
