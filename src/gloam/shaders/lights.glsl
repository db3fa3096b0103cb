// lights.glsl -- the scene's lights as uniform arrays (NUM_LIGHTS of them,
// ambient lights summed into u_ambient). All colours are linear and already
// multiplied by the light's intensity.
//   u_light_position[i]: xyz = position (point, spot) or the unit direction
//                        towards the light (directional); w = 1 or 0.
//   u_light_atten[i]:    (constant, linear, quadratic); (1, 0, 0) for directional.
//   u_light_spot[i]:     xyz = unit spot axis, w = cos(outer half-angle);
//                        w = -2 for lights without a cone.
//   u_light_spot_inner[i]: cos(inner half-angle) (-1 without a cone).
#ifndef NUM_LIGHTS
#define NUM_LIGHTS 0
#endif
uniform vec3 u_ambient;
#if NUM_LIGHTS > 0
uniform vec4 u_light_position[NUM_LIGHTS];
uniform vec3 u_light_color[NUM_LIGHTS];
uniform vec3 u_light_atten[NUM_LIGHTS];
uniform vec4 u_light_spot[NUM_LIGHTS];
uniform float u_light_spot_inner[NUM_LIGHTS];
#endif
