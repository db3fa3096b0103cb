// forward.frag -- the lit forward pass: surface -> lighting -> (techniques) -> output.
// Output is linear RGB; the sRGB framebuffer encodes it (REFERENCE.md: lighting
// in linear light, output encoded to sRGB).
// Technique chunks plug in at the marked points, each behind its define:
// environment mapping after lighting, fog just before output.
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in float v_view_depth;

uniform vec3 u_eye;           // camera position, world
uniform bool u_ortho;         // orthographic camera: V is the camera axis
uniform vec3 u_view_dir;      // unit camera forward, world (orthographic V = -u_view_dir)

out vec4 frag_color;
#ifdef VISIBILITY_OUTPUT
uniform int u_visibility_light;   // the visibility AOV: which light (lights.glsl index)
#endif

#include "material.glsl"
#include "blinn_phong.glsl"
#ifdef ENV_MATERIAL
#include "envmap.glsl"
#endif
#ifdef USE_FOG
#include "fog.glsl"
#endif

void main() {
    Surface s = material_surface(v_normal);
#ifdef VISIBILITY_OUTPUT
    frag_color = vec4(light_visibility(u_visibility_light, v_world, s.normal), 0.0, 0.0, 1.0);
    return;
#endif
    vec3 V = u_ortho ? -u_view_dir : normalize(u_eye - v_world);
    vec3 color = shade_blinn_phong(s, v_world, V);
#ifdef ENV_MATERIAL
    color = apply_envmap(color, s.albedo, s.normal, V, v_world);   // reflection / refraction
#endif
#ifdef USE_FOG
    color = apply_fog(color, v_world, v_view_depth);   // c = f c_surface + (1 - f) c_fog
#endif
    frag_color = vec4(color, 1.0);
}
