// fog/fog_sky.glsl -- the fog's `sky` hook: the background seen through the fog.
// The sky is at infinite distance: linear, exp and exp2 give the fog colour
// there; height fog integrates to infinity (finite only looking up); volumetric
// composites the march, whose length for the sky is u_vol_max (the camera's far
// plane, or fog.max_distance).
#include "fog/fog.glsl"
#if FOG_MODE == FOG_VOLUMETRIC
uniform float u_vol_max;
#endif

vec3 fog_sky(vec3 c, vec3 origin, vec3 dir) {
#if FOG_MODE == FOG_VOLUMETRIC
    vec4 v = volume_at(u_vol_max);
    return c * v.a + v.rgb;
#elif FOG_MODE == FOG_HEIGHT
    return mix(u_fog_color, c, exp(-height_optical_depth(origin, dir, -1.0)));
#else
    return u_fog_color;
#endif
}
