// core/view_ray.glsl -- the camera ray through this pixel, for screen passes drawn
// with core/fullscreen.vert and VIEW_RAY (v_near_point, v_far_point interpolated).
// Perspective: the ray starts at the eye. Orthographic: at the eye plane. Either
// way a distance along the ray matches what distance.frag and fog.glsl use.
in vec3 v_near_point;
in vec3 v_far_point;
#include "core/camera.glsl"
uniform float u_near;

void view_ray(out vec3 origin, out vec3 dir) {
    dir = normalize(v_far_point - v_near_point);
    origin = u_ortho ? v_near_point - u_view_dir * u_near : u_eye;
}
