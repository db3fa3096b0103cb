// shadows/bounds.frag -- one level of a shadow buffer's depth-bounds pyramid
// (techniques/shadows/bounds.py): per texel the (min, max) of the light depths.
//   BOUNDS_REDUCE: level L's plain bounds from level L - 1's (2 x 2 texels; the
//       last texel of an odd side takes the leftover row or column too, so no
//       texel of the finer level is left out);
//   else: the dilated bounds, the 3 x 3 neighbourhood of a plain level's texels,
//       which is what the lookups read: texel p of level L covers at least 2^L
//       buffer texels around any point inside it (shadows/shadow_map.glsl,
//       depth_bounds).
// BOUNDS_FROM_DEPTH: the source is the depth buffer itself (one channel).
// Reads: u_source.
uniform sampler2D u_source;
out vec2 out_bounds;

vec2 fetch_bounds(ivec2 q) {
#ifdef BOUNDS_FROM_DEPTH
    return texelFetch(u_source, q, 0).rr;
#else
    return texelFetch(u_source, q, 0).rg;
#endif
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 hi = textureSize(u_source, 0) - 1;
    vec2 b = vec2(1.0, 0.0);
#ifdef BOUNDS_REDUCE
    ivec2 lo = 2 * p;
    ivec2 n = ivec2(2) + ivec2(equal(lo + 2, hi));
    for (int y = 0; y < n.y; ++y) {
        for (int x = 0; x < n.x; ++x) {
            vec2 v = fetch_bounds(min(lo + ivec2(x, y), hi));
            b = vec2(min(b.x, v.x), max(b.y, v.y));
        }
    }
#else
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            vec2 v = fetch_bounds(clamp(p + ivec2(x, y), ivec2(0), hi));
            b = vec2(min(b.x, v.x), max(b.y, v.y));
        }
    }
#endif
    out_bounds = b;
}
