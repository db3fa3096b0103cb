// fog/volumetric_blur.frag -- a 3 x 3 depth-aware tent filter over the march result
// (low resolution): it averages out the per-pixel jitter of the step positions
// (which would otherwise show as a dither pattern once upsampled) without
// mixing across silhouettes: neighbours whose march length differs from this
// pixel's by more than 10 % are left out.
uniform sampler2D u_vol_raw;     // the march: rgb in-scatter, a transmittance
uniform sampler2D u_vol_dist;    // march length per pixel
out vec4 frag_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 hi = textureSize(u_vol_raw, 0) - 1;
    float d0 = texelFetch(u_vol_dist, p, 0).r;
    vec4 sum = vec4(0.0);
    float wsum = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            ivec2 q = clamp(p + ivec2(x, y), ivec2(0), hi);
            float d = texelFetch(u_vol_dist, q, 0).r;
            float w = (2.0 - abs(float(x))) * (2.0 - abs(float(y)));
            w *= abs(d - d0) <= 0.1 * d0 ? 1.0 : 0.0;
            sum += w * texelFetch(u_vol_raw, q, 0);
            wsum += w;
        }
    }
    frag_color = sum / wsum;
}
