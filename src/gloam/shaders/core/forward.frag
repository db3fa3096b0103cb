// core/forward.frag -- the camera pass: surface -> shading -> colour hooks -> output.
// Output is linear RGB; the sRGB framebuffer encodes it (docs/conventions.md: lighting
// in linear light, output encoded to sRGB). Techniques attach at the plug points:
//   surface     void f(Surface s, vec3 P), in uniform control flow (shadows' filters)
//   visibility  float light_visibility(int i, vec3 P, vec3 N)   (shadows)
//   shade       vec3 shade(Surface s, vec3 P, vec3 V)            (Blinn-Phong)
//   color       c = f(c, s, P, V), in order                      (environment, fog)
// Reads: v_world, v_view_depth (core/mesh.vert), the camera (core/camera.glsl).
in vec3 v_world;
in float v_view_depth;
#include "core/camera.glsl"

#ifdef SOFT_VIS_OUTPUT
// the soft-shadow pre-pass (techniques/shadows/filtered.py): per channel m the
// raw visibility of light u_soft_light[m], the world radius of its filter kernel
// in pixels, and the surface (view depth, view-space normal) for the filter's
// depth and normal weights
layout(location = 0) out vec4 frag_color;
layout(location = 1) out vec4 soft_radius;
layout(location = 2) out vec4 soft_geom;
uniform ivec4 u_soft_light;
uniform mat4 u_view;
#else
out vec4 frag_color;
#endif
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
#ifdef SOFT_VIS_OUTPUT
    vec4 vis = vec4(1.0);
    vec4 px = vec4(0.0);
    for (int m = 0; m < 4; ++m) {
        int i = u_soft_light[m];
        if (i >= 0) {
            vis[m] = g_light_vis[i];
            px[m] = g_light_px[i];
        }
    }
    vec3 n = normalize(mat3(u_view) * s.geometric);
    frag_color = vis;
    soft_radius = px / SOFT_RADIUS_RANGE;   // 8-bit: pixels over a range
    soft_geom = vec4(v_view_depth, n);
#elif defined(VISIBILITY_OUTPUT)
    frag_color = vec4(light_visibility(u_visibility_light, v_world, s.geometric), 0.0, 0.0, 1.0);
#else   // (compiled out, not returned from: llvmpipe would run it, masked)
    vec3 V = u_ortho ? -u_view_dir : normalize(u_eye - v_world);
    vec3 color = shade(s, v_world, V);
    color = plug_color(color, s, v_world, V);
    frag_color = vec4(color, 1.0);
#endif
}
