// fog/fog_color.glsl -- the fog's `color` hook in the camera pass: the object's
// colour seen through the fog, unless the object is drawn unfogged (OBJECT_FOG).
// Reads: v_view_depth (core/mesh.vert), the object's flags (core/object.glsl);
// volumetric: the screen-space slope of the surface (fog_surface_slope), taken
// before the condition so that derivatives stay in uniform control flow.
#include "fog/fog.glsl"

vec3 fog_color(vec3 c, Surface s, vec3 P, vec3 V) {
#if FOG_MODE == FOG_VOLUMETRIC
    vec2 slope = fog_surface_slope(fog_radial(P, v_view_depth));   // outside the condition
#else
    vec2 slope = vec2(0.0);
#endif
    return object_flag(OBJECT_FOG) ? apply_fog(c, P, v_view_depth, slope) : c;
}
