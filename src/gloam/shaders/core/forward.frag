// core/forward.frag -- the camera pass: surface -> shading -> colour hooks -> output.
// Output is linear RGB; the sRGB framebuffer encodes it (REFERENCE.md: lighting
// in linear light, output encoded to sRGB). Techniques attach at the plug points:
//   surface     void f(Surface s, vec3 P), in uniform control flow (shadows' filters)
//   visibility  float light_visibility(int i, vec3 P, vec3 N)   (shadows)
//   shade       vec3 shade(Surface s, vec3 P, vec3 V)            (Blinn-Phong)
//   color       c = f(c, s, P, V), in order                      (environment, fog)
// Reads: v_world, v_view_depth (core/mesh.vert), the camera (core/camera.glsl).
in vec3 v_world;
in float v_view_depth;
#include "core/camera.glsl"

out vec4 frag_color;
#ifdef VISIBILITY_OUTPUT
uniform int u_visibility_light;   // the visibility AOV: which light (lights.glsl index)
#endif

#include "core/material.glsl"
#plug surface
#plug visibility
#plug shade
#plug color

void main() {
    Surface s = material_surface(v_normal);
    plug_surface(s, v_world);
#ifdef VISIBILITY_OUTPUT
    frag_color = vec4(light_visibility(u_visibility_light, v_world, s.geometric), 0.0, 0.0, 1.0);
    return;
#endif
    vec3 V = u_ortho ? -u_view_dir : normalize(u_eye - v_world);
    vec3 color = shade(s, v_world, V);
    color = plug_color(color, s, v_world, V);
    frag_color = vec4(color, 1.0);
}
