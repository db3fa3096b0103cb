// background.frag -- the background (sky) seen through the fog: drawn last, at the
// far plane, only where no surface is (depth test <=). The sky is at infinite distance:
// linear, exp and exp2 give the fog colour there; height fog integrates to
// infinity (finite only looking up); volumetric composites the march, whose
// length for the sky is the camera's far plane (or fog.max_distance).
#include "view_ray.glsl"
#include "fog.glsl"
uniform vec3 u_background;    // linear
uniform vec2 u_viewport;
uniform float u_vol_max;      // volumetric: the sky's march length
out vec4 frag_color;

void main() {
    vec3 origin, dir;
    view_ray(origin, dir);
    vec3 c = u_background;
#if FOG_MODE == 4
    vec4 v = volume_at(u_vol_max);
    c = c * v.a + v.rgb;
#elif FOG_MODE == 3
    c = mix(u_fog_color, c, exp(-height_optical_depth(origin, dir, -1.0)));
#else
    c = u_fog_color;
#endif
    frag_color = vec4(c, 1.0);
}
