// core/background.frag -- the sky, drawn after the camera pass at the far plane
// where no surface is (depth test <=): the scene's background colour, then the
// `sky` hooks in order: c = f(c, origin, dir) (the environment map as a skybox,
// then the fog the sky is seen through).
// Reads: the pixel's view ray (core/view_ray.glsl), u_background (linear).
#include "core/view_ray.glsl"
uniform vec3 u_background;
out vec4 frag_color;

#plug sky

void main() {
    vec3 origin, dir;
    view_ray(origin, dir);
    frag_color = vec4(plug_sky(u_background, origin, dir), 1.0);
}
