// core/fxaa.frag -- fast approximate anti-aliasing, a post-process of the resolved
// frame (render.aa = "fxaa"), after Lottes' FXAA 3.11 "quality" algorithm:
// 1. local contrast of the pixel and its 4 neighbours in perceptual luma; below
//    the threshold the pixel is left as it is (flat areas), and so is a one-pixel
//    pattern such as a checkerboard texture (detail, not an edge);
// 2. the edge's orientation from the 3 x 3 second differences, and its side (the
//    neighbour across the larger gradient);
// 3. a search along the edge, both ways, for its ends (where the luma pair
//    across the edge departs from the edge's mean by a quarter of its gradient);
// 4. the pixel's colour re-sampled across the edge by the coverage the nearer end
//    implies (a staircase becomes a ramp), or by the sub-pixel estimate from the
//    3 x 3 mean, whichever is larger.
// Reads the luma texture for the search and the sRGB colour (linear values through
// the sampler) for the result; writes linear (the target encodes sRGB).
uniform sampler2D u_color;
uniform sampler2D u_luma;      // perceptual luma of u_color (core/fxaa_luma.frag)
uniform vec2 u_texel;          // 1 / size
uniform vec3 u_fxaa;           // edge threshold, minimum threshold, sub-pixel amount
out vec4 frag_color;

const int FXAA_STEPS = 10;
const float FXAA_STEP[10] = float[10](1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

float luma_at(vec2 uv) {
    return textureLod(u_luma, uv, 0.0).r;
}

void main() {
    vec2 uv = gl_FragCoord.xy * u_texel;
    float m = texelFetch(u_luma, ivec2(gl_FragCoord.xy), 0).r;
    float n = luma_at(uv + vec2(0.0, u_texel.y));
    float s = luma_at(uv - vec2(0.0, u_texel.y));
    float e = luma_at(uv + vec2(u_texel.x, 0.0));
    float w = luma_at(uv - vec2(u_texel.x, 0.0));
    float lo = min(m, min(min(n, s), min(e, w)));
    float hi = max(m, max(max(n, s), max(e, w)));
    float range = hi - lo;
    if (range < max(u_fxaa.y, hi * u_fxaa.x)) {
        frag_color = vec4(texelFetch(u_color, ivec2(gl_FragCoord.xy), 0).rgb, 1.0);
        return;
    }
    float ne = luma_at(uv + u_texel);
    float sw = luma_at(uv - u_texel);
    float se = luma_at(uv + vec2(u_texel.x, -u_texel.y));
    float nw = luma_at(uv + vec2(-u_texel.x, u_texel.y));
    // a one-pixel pattern (the 4 neighbours alike, the corners like the centre: a
    // checkerboard, fine texture) is detail, not a geometric edge: left sharp
    float corners = max(max(abs(ne - m), abs(nw - m)), max(abs(se - m), abs(sw - m)));
    float cross_spread = max(max(n, s), max(e, w)) - min(min(n, s), min(e, w));
    if (corners < 0.25 * range && cross_spread < 0.25 * range) {
        frag_color = vec4(texelFetch(u_color, ivec2(gl_FragCoord.xy), 0).rgb, 1.0);
        return;
    }
    // 2. orientation: |second difference| across rows vs across columns
    float edge_h = abs(nw + ne - 2.0 * n) + 2.0 * abs(w + e - 2.0 * m) + abs(sw + se - 2.0 * s);
    float edge_v = abs(nw + sw - 2.0 * w) + 2.0 * abs(n + s - 2.0 * m) + abs(ne + se - 2.0 * e);
    bool horizontal = edge_h >= edge_v;   // the edge runs along x: step across it in y
    float l1 = horizontal ? s : w;        // the two neighbours across the edge
    float l2 = horizontal ? n : e;
    float g1 = abs(l1 - m);
    float g2 = abs(l2 - m);
    bool first = g1 >= g2;
    float gradient = 0.25 * max(g1, g2);
    float step_len = horizontal ? u_texel.y : u_texel.x;
    float pair = 0.5 * ((first ? l1 : l2) + m);   // the luma on the edge itself
    if (first) step_len = -step_len;
    vec2 on_edge = uv + (horizontal ? vec2(0.0, 0.5 * step_len) : vec2(0.5 * step_len, 0.0));
    vec2 along = horizontal ? vec2(u_texel.x, 0.0) : vec2(0.0, u_texel.y);
    // 3. walk both ways until the luma on the edge line departs from `pair`
    vec2 p1 = on_edge - along;
    vec2 p2 = on_edge + along;
    float d1 = luma_at(p1) - pair;
    float d2 = luma_at(p2) - pair;
    bool done1 = abs(d1) >= gradient;
    bool done2 = abs(d2) >= gradient;
    for (int i = 1; i < FXAA_STEPS && !(done1 && done2); ++i) {
        if (!done1) {
            p1 -= along * FXAA_STEP[i];
            d1 = luma_at(p1) - pair;
            done1 = abs(d1) >= gradient;
        }
        if (!done2) {
            p2 += along * FXAA_STEP[i];
            d2 = luma_at(p2) - pair;
            done2 = abs(d2) >= gradient;
        }
    }
    float dist1 = horizontal ? uv.x - p1.x : uv.y - p1.y;
    float dist2 = horizontal ? p2.x - uv.x : p2.y - uv.y;
    bool nearer1 = dist1 < dist2;
    float dmin = min(dist1, dist2);
    float span = dist1 + dist2;
    // the end the pixel is nearer to must bend the right way (the staircase's step)
    bool m_below = m - pair < 0.0;
    bool bends = ((nearer1 ? d1 : d2) < 0.0) != m_below;
    float edge_offset = bends ? 0.5 - dmin / span : 0.0;
    // 4. sub-pixel aliasing (a feature thinner than a pixel): the 3 x 3 mean's contrast
    float mean = (2.0 * (n + s + e + w) + ne + nw + se + sw) / 12.0;
    float sub = clamp(abs(mean - m) / range, 0.0, 1.0);
    sub = smoothstep(0.0, 1.0, sub);
    float sub_offset = sub * sub * u_fxaa.z;
    float offset = max(edge_offset, sub_offset);
    vec2 at = uv + (horizontal ? vec2(0.0, offset * step_len) : vec2(offset * step_len, 0.0));
    frag_color = vec4(textureLod(u_color, at, 0.0).rgb, 1.0);
}
