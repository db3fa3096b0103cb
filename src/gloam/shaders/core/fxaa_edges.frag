// core/fxaa_edges.frag -- FXAA's second pass: FXAA's contrast tests (the local
// range against the thresholds, and the one-pixel-pattern exception of
// core/fxaa.frag, its corners tested on the NE-SW diagonal) on the luma texture,
// into a depth-only target: a pixel without an edge gets the triangle's depth, 1;
// an edge pixel is discarded, keeping the cleared depth 0, so the third pass
// (core/fxaa.frag, depth test ">") shades only edge pixels: a software rasterizer
// skips the rest of the frame's blocks. (The colour is copied by a blit.)
uniform sampler2D u_luma;
uniform vec3 u_fxaa;           // edge threshold, minimum threshold, sub-pixel amount

uniform vec2 u_texel;
#extension GL_ARB_texture_gather : enable

bool edge() {
    // two gathers: (n, ne, e, m) around the pixel's upper right corner and
    // (w, m, s, sw) around its lower left one (clamped at the borders)
    vec4 a = textureGather(u_luma, (gl_FragCoord.xy + 0.5) * u_texel);
    vec4 b = textureGather(u_luma, (gl_FragCoord.xy - 0.5) * u_texel);
    float m = a.w, n = a.x, e = a.z, ne = a.y, s = b.z, w = b.x, sw = b.w;
    float lo = min(m, min(min(n, s), min(e, w)));
    float hi = max(m, max(max(n, s), max(e, w)));
    float range = hi - lo;
    if (range < max(u_fxaa.y, hi * u_fxaa.x)) return false;
    float corners = max(abs(ne - m), abs(sw - m));
    float cross_spread = max(max(n, s), max(e, w)) - min(min(n, s), min(e, w));
    return !(corners < 0.25 * range && cross_spread < 0.25 * range);
}

void main() {
    if (edge()) discard;
}
