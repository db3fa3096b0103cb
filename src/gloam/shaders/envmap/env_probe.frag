// envmap/env_probe.frag -- the environment sampler evaluated at given directions, one per
// pixel (u_directions, world or map space): conversions between layouts and the
// tests of the GLSL samplers against gloam.techniques.envmap.mapping.
#include "envmap/envmap.glsl"
uniform sampler2D u_directions;   // RGB32F, one direction per texel (0: write black)
uniform float u_lod;
out vec4 frag_color;

void main() {
    vec3 d = texelFetch(u_directions, ivec2(gl_FragCoord.xy), 0).xyz;
    frag_color = dot(d, d) > 0.0 ? vec4(env_sample(d, u_lod), 1.0) : vec4(0.0, 0.0, 0.0, 1.0);
}
