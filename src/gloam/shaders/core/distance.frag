// core/distance.frag -- the distance along the camera ray to the surface (radial from
// the eye; along the axis for an orthographic camera): the volumetric fog's
// march length, one per low-resolution pixel.
in vec3 v_world;
in float v_view_depth;
#include "core/camera.glsl"
out float out_distance;

void main() {
    out_distance = u_ortho ? v_view_depth : length(v_world - u_eye);
}
