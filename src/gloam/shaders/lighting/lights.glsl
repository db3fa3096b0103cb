// lighting/lights.glsl -- the scene's lights as uniform arrays (NUM_LIGHTS of them,
// ambient lights summed into u_ambient). All colours are linear and already
// multiplied by the light's intensity.
//   u_light_position[i]: xyz = position (point, spot) or the unit direction
//                        towards the light (directional); w = 1 or 0.
//   u_light_atten[i]:    (constant, linear, quadratic); (1, 0, 0) for directional.
//   u_light_spot[i]:     xyz = unit spot axis, w = cos(outer half-angle);
//                        w = -2 for lights without a cone.
//   u_light_spot_inner[i]: cos(inner half-angle) (-1 without a cone).
#ifndef LIGHTS_GLSL  // included once (the fog's capture stand-in reads the lights too)
#define LIGHTS_GLSL
#ifndef NUM_LIGHTS
#define NUM_LIGHTS 0
#endif
// LIGHTS_DIRECTIONAL, LIGHTS_SPOT: bit masks of the lights' kinds (bit i: light i;
// techniques/lighting/feature.py), literal, so that light_incident(i, ...) keeps
// only what light i's kind needs once a loop over the lights is unrolled. A
// program built without them treats every light as any kind.
#ifdef LIGHTS_DIRECTIONAL
#define LIGHT_DIRECTIONAL(i) (((LIGHTS_DIRECTIONAL >> (i)) & 1) != 0)
#define LIGHT_SPOT(i) (((LIGHTS_SPOT >> (i)) & 1) != 0)
#else
#define LIGHT_DIRECTIONAL(i) false
#define LIGHT_SPOT(i) true
#endif
uniform vec3 u_ambient;
#if NUM_LIGHTS > 0
uniform vec4 u_light_position[NUM_LIGHTS];
uniform vec3 u_light_color[NUM_LIGHTS];
uniform vec3 u_light_atten[NUM_LIGHTS];
uniform vec4 u_light_spot[NUM_LIGHTS];
uniform float u_light_spot_inner[NUM_LIGHTS];
#endif

#if NUM_LIGHTS > 0
// The light arriving at P from light i: colour * intensity * attenuation * spot
// cone (radiance in gloam's units), and L, the unit direction from P towards it.
vec3 light_incident(int i, vec3 P, out vec3 L) {
    vec4 lp = u_light_position[i];
    if (LIGHT_DIRECTIONAL(i)) {   // compile-time: no distance, no cone
        L = lp.xyz;
        return u_light_color[i];
    }
    vec3 to_light = lp.xyz - P * lp.w;          // directional: w = 0
    float d2 = dot(to_light, to_light);
    float inv_d = inversesqrt(d2);
    L = to_light * inv_d;
    vec3 k = u_light_atten[i];
    float d = d2 * inv_d;
    float falloff = 1.0 / (k.x + k.y * d + k.z * d2);
    if (!LIGHT_SPOT(i)) return u_light_color[i] * falloff;
    // spot cone: smoothstep from the outer to the inner half-angle
    vec4 spot = u_light_spot[i];
    float cos_a = dot(-L, spot.xyz);
    float t = clamp((cos_a - spot.w) / max(u_light_spot_inner[i] - spot.w, 1e-6), 0.0, 1.0);
    return u_light_color[i] * (falloff * t * t * (3.0 - 2.0 * t));
}

// Whether light i's cone reaches P at all (always for a light without one): the
// shadow lookups skip their work where it does not (shadows/shadow_map.glsl).
bool light_in_cone(int i, vec3 P) {
    if (!LIGHT_SPOT(i)) return true;
    vec4 lp = u_light_position[i];
    vec3 to_light = lp.xyz - P * lp.w;
    vec4 spot = u_light_spot[i];
    return dot(-to_light, spot.xyz) > spot.w * length(to_light);
}
#endif
#endif  // LIGHTS_GLSL
