// envmap/env_sky.glsl -- the environment's `sky` hook: the map as the skybox, with
// the orientation the reflections use, filtered over the pixel's footprint.
#include "envmap/envmap.glsl"

vec3 env_sky(vec3 c, vec3 origin, vec3 dir) {
    return env_sample_pixel(dir, 0.0);
}
