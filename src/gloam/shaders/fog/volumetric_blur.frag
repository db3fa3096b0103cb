// fog/volumetric_blur.frag -- a 3 x 3 depth-aware filter over the march result (low
// resolution): it averages out the per-pixel jitter of the step positions (which
// would otherwise show as a dither pattern once upsampled) without mixing across
// silhouettes. Every 3 x 3 block of the march holds each of its 9 jitter strata
// once, and every run of 3 in a row or a column 3 different ones
// (volumetric.frag), so the box of 9 texels, or the row or column of them kept
// beside a silhouette, averages stratified samples.
// - Which neighbours: those on this texel's surface (fog/volume_filter.glsl): q
//   predicted from this texel with the slope of its gentler side along each
//   axis (minmod: at a silhouette the other side jumps). A ground seen at a
//   grazing angle, whose march length changes by any fraction from texel to
//   texel, keeps all its neighbours.
// - What: each neighbour's in-scattered light carried to this texel's march
//   length (fog_carry: by the in-scattering at its ray's end), so that a
//   neighbour's longer or shorter ray does not brighten or darken it.
// - How: a local linear fit (a plane in the texel offsets) of the kept
//   neighbours, evaluated at this texel. Inside a surface it is their mean;
//   beside a silhouette, where one side is left out, a plain mean would be
//   pulled towards the side kept by the fog's gradient there (a dark or bright
//   line along the silhouette), the fit is not: unbiased for a linear
//   gradient, and never noisier than the texel alone. The fit's gradient is kept too: the
//   upsample carries a texel to the pixels beside it with it.
// Reads the march's two targets, (L, D) and (|E|, path(D)) (volumetric.frag);
// writes (L, gradient) (fog/volume_filter.glsl).
#include "fog/volume_filter.glsl"
uniform sampler2D u_vol_raw;      // L, D
uniform sampler2D u_vol_raw_end;  // |E|, path(D)
out vec4 frag_color;

float minmod(float a, float b) {
    return a * b <= 0.0 ? 0.0 : (abs(a) < abs(b) ? a : b);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 hi = textureSize(u_vol_raw, 0) - 1;
    vec4 texel[9];
    vec2 end[9];
    float q[9];
    for (int k = 0; k < 9; ++k) {
        ivec2 t = clamp(p + ivec2(k % 3 - 1, k / 3 - 1), ivec2(0), hi);
        texel[k] = texelFetch(u_vol_raw, t, 0);
        end[k] = texelFetch(u_vol_raw_end, t, 0).rg;
        q[k] = fog_surface_coord(texel[k].a);
    }
    float q0 = q[4];
    float path0 = end[4].y;
    // the surface's slope along x and y, from its gentler side (texels 3 and 5:
    // left and right, 1 and 7: below and above)
    vec2 slope = vec2(minmod(q[5] - q0, q0 - q[3]), minmod(q[7] - q0, q0 - q[1]));
    // weighted sums of the local linear fit v = a + g . o (o: texel offset)
    float w[9];
    vec3 L[9];
    float s0 = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
    vec3 b0 = vec3(0.0), bx = vec3(0.0), by = vec3(0.0);
    for (int k = 0; k < 9; ++k) {
        ivec2 io = ivec2(k % 3 - 1, k / 3 - 1);
        vec2 o = vec2(io);
        bool inside = all(greaterThanEqual(p + io, ivec2(0))) && all(lessThanEqual(p + io, hi));
        w[k] = inside ? fog_same_surface(fog_surface_miss(texel[k].a, q0 + dot(o, slope))) : 0.0;
        float lum = fog_luminance(texel[k].rgb);
        float eps = lum > 0.0 ? end[k].x / lum : 0.0;
        L[k] = fog_carry(texel[k].rgb, eps, end[k].y, path0);   // at this texel's length
        s0 += w[k];
        sx += w[k] * o.x;
        sy += w[k] * o.y;
        sxx += w[k] * o.x * o.x;
        sxy += w[k] * o.x * o.y;
        syy += w[k] * o.y * o.y;
        b0 += w[k] * L[k];
        bx += (w[k] * o.x) * L[k];
        by += (w[k] * o.y) * L[k];
    }
    // (a, g) = the inverse of the symmetric normal matrix [s0 sx sy; sx sxx sxy;
    // sy sxy syy] times (b0, bx, by), by cofactors; a small ridge on the slopes
    // keeps it defined (and the slope across 0) where the kept texels lie on a line
    float d = sxx + 1e-3 * s0, f = syy + 1e-3 * s0;
    float c00 = d * f - sxy * sxy;
    float c01 = sy * sxy - sx * f;
    float c02 = sx * sxy - sy * d;
    float c11 = s0 * f - sy * sy;
    float c12 = sx * sy - s0 * sxy;
    float c22 = s0 * d - sx * sx;
    float det = s0 * c00 + sx * c01 + sy * c02;
    vec3 fit = (c00 * b0 + c01 * bx + c02 * by) / det;
    vec3 mean = b0 / s0;
    vec3 lb = vec3(fog_luminance(b0), fog_luminance(bx), fog_luminance(by));
    vec2 g = vec2(dot(vec3(c01, c11, c12), lb), dot(vec3(c02, c12, c22), lb)) / det;
    // The fit corrects the mean for the gradient where the kept texels lie to
    // one side; where few are kept (a silhouette's corner) the correction is
    // mostly the march's jitter noise. Kept in proportion c^2 / (c^2 + its
    // variance): c the correction, its variance the residual variance of the fit
    // (the noise) times the correction's gain over the texels' weights
    // (James-Stein-like shrinkage to the mean).
    float fit_lum = fog_luminance(fit), mean_lum = fog_luminance(mean);
    float resid = 0.0, gain = 0.0;
    for (int k = 0; k < 9; ++k) {
        vec2 o = vec2(float(k % 3 - 1), float(k / 3 - 1));
        float r = fog_luminance(L[k]) - fit_lum - dot(g, o);
        resid += w[k] * r * r;
        float h = w[k] * ((c00 + c01 * o.x + c02 * o.y) / det - 1.0 / s0);
        gain += h * h;
    }
    float dof = s0 - 3.0;   // the fit's degrees of freedom (weights: 1 per texel)
    float noise = resid / max(dof, 1e-3);
    float c = fit_lum - mean_lum;
    float keep = clamp(dof, 0.0, 1.0) * c * c / max(c * c + noise * gain, 1e-30);
    // (a fit may dip below 0 beside a bright texel: light is not negative)
    vec3 a = max(mix(mean, fit, keep), vec3(0.0));
    float lum = fog_luminance(a);
    vec2 gamma = lum > 0.0 ? (keep / lum) * g : vec2(0.0);
    frag_color = vec4(a, fog_pack_gradient(gamma));
}
