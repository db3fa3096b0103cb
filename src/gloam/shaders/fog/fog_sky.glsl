// fog/fog_sky.glsl -- the fog's `sky` hook: the background seen through the fog.
// The sky is at infinite distance: linear, exp and exp2 give the fog colour
// there; height fog integrates to infinity (finite only looking up); volumetric
// composites the march, whose length for the sky is u_vol_max (the camera's far
// plane, or fog.max_distance); FOG_INSCATTER (volumetric fog's stand-in in
// environment captures, fog/fog.glsl) integrates the same length without shadows.
#include "fog/fog.glsl"
#if FOG_MODE == FOG_VOLUMETRIC
uniform float u_vol_max;
uniform vec2 u_vol_sky;   // the sky's transmittance exp(-sigma_t u_vol_max) and its path
#endif
#ifdef FOG_INSCATTER
uniform float u_fog_sky_distance;  // the sky seen through this much fog (captures)
#endif

vec3 fog_sky(vec3 c, vec3 origin, vec3 dir) {
#if FOG_MODE == FOG_VOLUMETRIC
    // every sky texel marched u_vol_max: the same distance, no slope
    vec3 L = volume_light(fog_surface_coord(u_vol_max), vec2(0.0), u_vol_sky.y, false);
    return c * u_vol_sky.x + L;
#elif FOG_MODE == FOG_HEIGHT
    return mix(u_fog_color, c, exp(-height_optical_depth(origin, dir, -1.0)));
#elif defined(FOG_INSCATTER)
    vec4 v = fog_inscatter(origin, dir, u_fog_sky_distance);
    return c * v.a + v.rgb;
#else
    return u_fog_color;
#endif
}
