// shadows/moments_blur.frag -- one direction of the separable Gaussian prefilter
// of a moment shadow map, kept inside each tile of a point light's atlas (edge
// texels repeated: no face bleeds into its neighbour).
// Reads: u_source (moments), u_direction ((1, 0) or (0, 1)), u_sigma (texels),
// u_tiles (tiles across and down).
uniform sampler2D u_source;
uniform vec2 u_direction;
uniform float u_sigma;
uniform vec2 u_tiles;
out vec4 out_moments;

void main() {
    ivec2 size = textureSize(u_source, 0);
    ivec2 tile_size = ivec2(vec2(size) / u_tiles);
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 tile = p / tile_size;
    ivec2 lo = tile * tile_size;
    ivec2 hi = lo + tile_size - 1;
    int radius = int(ceil(2.5 * u_sigma));
    vec4 sum = vec4(0.0);
    float wsum = 0.0;
    for (int t = -radius; t <= radius; ++t) {
        float w = exp(-0.5 * float(t * t) / max(u_sigma * u_sigma, 1e-6));
        ivec2 q = clamp(p + ivec2(u_direction) * t, lo, hi);
        sum += w * texelFetch(u_source, q, 0);
        wsum += w;
    }
    out_moments = sum / wsum;
}
