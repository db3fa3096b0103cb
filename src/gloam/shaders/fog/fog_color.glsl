// fog/fog_color.glsl -- the fog's `color` hook in the camera pass: the object's
// colour seen through the fog, unless the object is drawn unfogged (OBJECT_FOG).
// Reads: v_view_depth (core/mesh.vert), the object's flags (core/object.glsl).
#include "fog/fog.glsl"

vec3 fog_color(vec3 c, Surface s, vec3 P, vec3 V) {
    return object_flag(OBJECT_FOG) ? apply_fog(c, P, v_view_depth) : c;
}
