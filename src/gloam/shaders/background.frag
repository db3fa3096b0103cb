// background.frag -- the background (sky), drawn last at the far plane, only
// where no surface is (depth test <=): the environment map as a skybox
// (USE_ENVMAP, the same sampler and orientation the reflections use) or the
// scene's background colour, then seen through the fog (USE_FOG). The sky is
// at infinite distance: linear, exp and exp2 give the fog colour there; height
// fog integrates to infinity (finite only looking up); volumetric composites
// the march, whose length for the sky is the camera's far plane (or
// fog.max_distance).
#include "view_ray.glsl"
#ifdef USE_FOG
#include "fog.glsl"
uniform float u_vol_max;      // volumetric: the sky's march length
#endif
#ifdef USE_ENVMAP
#include "envmap.glsl"
#endif
uniform vec3 u_background;    // linear
out vec4 frag_color;

void main() {
    vec3 origin, dir;
    view_ray(origin, dir);
#ifdef USE_ENVMAP
    vec3 c = env_sample_pixel(dir, 0.0);   // the level of the pixel's footprint
#else
    vec3 c = u_background;
#endif
#ifdef USE_FOG
#if FOG_MODE == 4
    vec4 v = volume_at(u_vol_max);
    c = c * v.a + v.rgb;
#elif FOG_MODE == 3
    c = mix(u_fog_color, c, exp(-height_optical_depth(origin, dir, -1.0)));
#else
    c = u_fog_color;
#endif
#endif
    frag_color = vec4(c, 1.0);
}
