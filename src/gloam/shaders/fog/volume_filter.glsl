// fog/volume_filter.glsl -- what the volumetric fog's blur (volumetric_blur.frag)
// and upsample (fog.glsl) share: which march results lie on one surface, and a
// march result carried to a nearby distance.
// - One surface: on a plane, q = 1 / distance is affine in screen position
//   whatever angle the plane is seen at (1 / z_eye is, and distance / z_eye
//   changes by well under 1 % over the few pixels compared); with an
//   orthographic camera q = distance (= z_eye). A texel is on the reference's
//   surface where its q agrees with the q that surface's plane predicts there,
//   within FOG_SURFACE_TOL of q: a ground seen at a grazing angle passes (its
//   distance changes from texel to texel by any fraction, by the predicted
//   amount), a silhouette fails.
// - Another distance: per ray of length D the march (volumetric.frag) keeps the
//   in-scattered light L(D) and E = sigma_s S(D), the in-scattering per unit
//   length at the ray's end: dL/dD = E T(D). Neighbouring rays of a surface
//   differ most in length (at a grazing angle by several % per pixel): the blur
//   carries each neighbour to the texel's own length first, L(d) = L(D) +
//   E (path(d) - path(D)) to first order, path(x) the integral of the
//   transmittance exp(-sigma_t t) over [0, x] (fog_carry; E taken in L's colour).
// - Another position: the blur keeps the gradient g of |L| across the screen, per
//   texel and relative to |L| (|.|: luminance), so that the upsample can carry a
//   texel to a pixel beside it, L (1 + g . offset); packed into one float
//   beside L (fog_pack_gradient).
// Defines: FOG_ORTHO for an orthographic camera.
#ifndef GLOAM_FOG_VOLUME_FILTER_GLSL
#define GLOAM_FOG_VOLUME_FILTER_GLSL

const float FOG_SURFACE_TOL = 0.05;

float fog_surface_coord(float dist) {
#ifdef FOG_ORTHO
    return dist;
#else
    return 1.0 / max(dist, 1e-30);
#endif
}

// how far a texel of march length `dist` lies off the plane that predicts q
// there, relative to the texel's q (perspective: |1 / dist - q| dist)
float fog_surface_miss(float dist, float q) {
#ifdef FOG_ORTHO
    return abs(dist - q) / dist;
#else
    return abs(1.0 - q * dist);
#endif
}

// weight of a texel by its miss: 1 within the tolerance, fading to 0 at twice it
// (no seam where a curved surface's miss crosses the tolerance)
float fog_same_surface(float miss) {
    return clamp(2.0 - miss * (1.0 / FOG_SURFACE_TOL), 0.0, 1.0);
}

// the integral of exp(-sigma_t t) over [0, x]: (1 - exp(-sigma_t x)) / sigma_t
float fog_path(float sigma_t, float x) {
    float a = sigma_t * x;
    return a > 1e-3 ? (1.0 - exp(-a)) / sigma_t : x * (1.0 - 0.5 * a);
}

float fog_luminance(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// a march result's light L (eps = |E| / |L|, path(D) = path_D) carried to the
// length whose path is path_d
vec3 fog_carry(vec3 L, float eps, float path_D, float path_d) {
    return L * max(1.0 + eps * (path_d - path_D), 0.0);
}

// a relative gradient (clamped to +-FOG_GRADIENT_MAX per texel: a larger one is
// noise, or a change the first order does not carry) as two 11-bit fractions in
// the mantissa of one float in [1, 2): exact through an RGBA32F texel, and never
// a NaN or a denormal that a render target could alter
const float FOG_GRADIENT_MAX = 2.0;

float fog_pack_gradient(vec2 g) {
    vec2 n = floor((clamp(g / FOG_GRADIENT_MAX, -1.0, 1.0) * 0.5 + 0.5) * 2047.0 + 0.5);
    return 1.0 + (n.x * 2048.0 + n.y) * (1.0 / 8388608.0);
}

// the two 11-bit codes of a packed gradient; fog_gradient_of_code turns them (or a
// weighted mean of them: the map is affine) into the gradient
vec2 fog_gradient_code(float v) {
    float m = (v - 1.0) * 8388608.0;
    float x = floor(m * (1.0 / 2048.0));
    return vec2(x, m - x * 2048.0);
}

vec2 fog_gradient_of_code(vec2 n) {
    return (n * (2.0 / 2047.0) - 1.0) * FOG_GRADIENT_MAX;
}
#endif
