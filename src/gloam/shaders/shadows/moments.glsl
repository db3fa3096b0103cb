// shadows/moments.glsl -- filterable shadow maps: the visibility from prefiltered
// moments of the light depth (shadows/moments.frag; blurred and mipmapped once
// per buffer render), for slots whose SHADOW_FILTER_k is FILTER_VSM, FILTER_EVSM
// or FILTER_MSM. Depth z in [0, 1] is moment_depth's: 0 at the nearest caster, 1
// at the far plane (beyond every receiver); a perspective view's buffer depth, so
// that a plane's z is affine in the buffer's uv (techniques/shadows/moments.py).
//   VSM  (Donnelly and Lauritzen 2006): Chebyshev's bound from (E z, E z^2);
//   EVSM (Lauritzen et al. 2008): the bound of both exponential warps, the smaller;
//   MSM  (Peters and Klein 2015): four moments, the Hamburger reconstruction.
// Light bleeding (a lit gap where shadows overlap): visibility below u_shadow_moment.x
// is cut to 0 and the rest rescaled.
// With a light size (u_shadow_size.y > 0), soft shadows with contact hardening at a
// bounded number of fetches (up to five, then RING_READS): the moments over the light's
// footprint (mip levels of the search region, as PCSS's) give the blockers' mean depth (z_b = (E z - p z) /
// (1 - p), p the lit share: variance soft shadow maps, Yang et al. 2010; msm's
// from its four moments, as moment soft shadow maps, Peters et al. 2016); the
// penumbra width from similar triangles, blended over the regions that see
// blockers, picks the level the visibility is read at.
// Without one, the Gaussian prefilter (shadow.blur) is the penumbra.
// Where the depth bounds (bounds_decide, shadow_map.glsl) show that no texel within
// the light's reach is nearer than P, or that every one is, the result is 1 or 0
// with no moment read.
// Reads: u_shadow_moment[k] (x: bleeding, y: the prefilter's sigma in moment texels,
// z: top mip level, w: the prefilter's reach in buffer texels), u_shadow_moment_range[k],
// u_shadow_bounds_k, and shadow_map.glsl's per-slot uniforms.

// (a, b, x0): moment depth z = a - b / (x - x0) of linear depth x (moments.py's
// depth_map)
uniform vec3 u_shadow_moment_range[SHADOW_SLOTS];

float moment_depth(int k, float lin) {
    vec3 r = u_shadow_moment_range[k];
    return clamp(r.x - r.y / max(lin - r.z, 1e-30), 0.0, 1.0);
}

// moment_depth's inverse: the linear depth of moment depth z
float moment_linear(int k, float z) {
    vec3 r = u_shadow_moment_range[k];
    return r.z + r.y / max(r.x - z, 1e-30);
}

// P's place st in [-1, 1]^2 across a point light's face `tile` (atlas uv)
vec2 face_st(vec4 tile, vec2 uv) {
    return 2.0 * (uv - tile.xy) / tile.zw - 1.0;
}

float chebyshev(vec2 m, float t, float min_var) {
    if (t <= m.x) return 1.0;
    float var = max(m.y - m.x * m.x, min_var);
    float d = t - m.x;
    return var / (var + d * d);
}

float reduce_bleeding(float p, float amount) {
    return clamp((p - amount) / (1.0 - amount), 0.0, 1.0);
}

// the blocker search's region sizes, from the light's whole footprint down, and
// the octaves between them
const int SEARCH_LEVELS = 5;
const float SEARCH_STEP = 1.5;
// a region's claim on P's blockers (shadow_moments) fades in as its lit share
// falls from SEARCH_LIT.y to SEARCH_LIT.x, and out as its level rises past the
// one that fits their cone, over SEARCH_FIT_FADE octaves
const vec2 SEARCH_LIT = vec2(0.98, 0.995);
const float SEARCH_FIT_FADE = 0.5;

// the visibility's reads on a ring (shadow_moments), a seventh of a turn apart
#define RING_READS 7
const mat2 RING_TURN = mat2(0.62348980, 0.78183148, -0.78183148, 0.62348980);

// MSM: Hamburger's three-point reconstruction of moments b through depth z
// (Peters and Klein 2015, Algorithm 2): its other two points z2 <= z3, and b
// kept regular (the Hankel matrix of a single depth is singular)
vec4 msm_roots(vec4 b, float z, out float z2, out float z3) {
    b = mix(b, vec4(0.5, 1.0 / 3.0, 0.25, 0.2), 2e-4);   // keep the Hankel matrix regular
    // B c = (1, z, z^2), B = [[1, b1, b2], [b1, b2, b3], [b2, b3, b4]], solved
    // through B's LDL^T factorization (better conditioned than an inverse)
    float l32d22 = b.z - b.x * b.y;
    float d22 = b.y - b.x * b.x;
    float d33d22 = (b.w - b.y * b.y) * d22 - l32d22 * l32d22;
    float l32 = l32d22 / d22;
    vec3 c = vec3(1.0, z, z * z);
    c.y -= b.x;
    c.z -= b.y + l32 * c.y;
    c.y /= d22;
    c.z *= d22 / d33d22;
    c.y -= l32 * c.z;
    c.x -= dot(c.yz, b.xy);
    // roots z2 <= z3 of c3 x^2 + c2 x + c1 = 0
    float p = c.y / c.z;
    float q = c.x / c.z;
    float r = sqrt(max(p * p * 0.25 - q, 0.0));
    z2 = -p * 0.5 - r;
    z3 = -p * 0.5 + r;
    return b;
}

// MSM: the shadow intensity (1 - visibility) of depth z from moments b
float msm_intensity(vec4 b, float z) {
    float z2, z3;
    b = msm_roots(b, z, z2, z3);
    if (z <= z2) return 0.0;
    if (z <= z3) return (z * z3 - b.x * (z + z3) + b.y) / ((z3 - z2) * (z - z2));
    return 1.0 - (z2 * z3 - b.x * (z2 + z3) + b.y) / ((z - z2) * (z - z3));
}

// MSM: the blockers of a region from its four moments: the reconstruction's
// points in front of z, weighted as the first three moments say (w_i = (b2 -
// b1 (x_j + x_k) + x_j x_k) / ((x_i - x_j)(x_i - x_k)) over the points z, z2,
// z3), as a lit share and their mean depth. Where the region holds blockers at
// several depths and a receiver (curved casters, shadows overlapping), this is
// nearer the truth than two moments' two-depth estimate (region_blockers): on
// the random family (benchmarks/soft_random.py) msm's median / mean penumbra
// error went 0.066 / 0.079 -> 0.058 / 0.072 (scenes 3 and 17: 0.162 -> 0.128,
// 0.172 -> 0.134); the soft family is unchanged, the cube family 0.044 ->
// 0.047 median. As moment soft shadow mapping does (Peters et al. 2016).
float msm_blockers(vec4 b, float z, out float zb) {
    zb = z;
    if (z <= b.x) return 1.0;   // nothing in front on average: no blocker to size by
    float z2, z3;
    b = msm_roots(b, z, z2, z3);
    float w2 = z2 < z ? (b.y - b.x * (z + z3) + z * z3) / ((z2 - z) * (z2 - z3)) : 0.0;
    float w3 = z3 < z ? (b.y - b.x * (z + z2) + z * z2) / ((z3 - z) * (z3 - z2)) : 0.0;
    w2 = clamp(w2, 0.0, 1.0);
    w3 = clamp(w3, 0.0, 1.0);
    float wb = w2 + w3;
    if (wb > 1e-6) zb = clamp((w2 * z2 + w3 * z3) / wb, 0.0, z);
    return 1.0 - min(wb, 1.0);
}

// EVSM: the positive warp's bound, the tighter of the two (its exponent is the
// larger), takes this share of the bleeding cut, the negative's all of it. A cut
// darkens the inner penumbra; the bleeding where shadows overlap is the negative
// warp's. Measured on the soft-shadow family (1024-ray reference), worst grain /
// bleed / pen_mae with the positive's share 1, 0.9, 0.8, 0.7: 0.0205 / 0.015 /
// 0.040, 0.0195 / 0.016 / 0.041, 0.0186 / 0.017 / 0.043, 0.0186 / 0.017 / 0.044
// (directional lights' narrow penumbrae gain most: a sun over a pole 0.0205 ->
// 0.0186; wide ones under point lights lose a little: 0.040 -> 0.043)
#define EVSM_POSITIVE_CUT 0.8
float moments_visibility(vec4 m, int kind, float z, float bleeding) {
    float v;
    if (kind == FILTER_EVSM) {
        float w = 2.0 * z - 1.0;
        float pos = exp(float(EVSM_POSITIVE) * w);
        float neg = -exp(-float(EVSM_NEGATIVE) * w);
        float dp = float(EVSM_POSITIVE) * pos;
        float dn = float(EVSM_NEGATIVE) * neg;
        // each warp's bound cut as it bleeds (EVSM_POSITIVE_CUT)
        return min(reduce_bleeding(chebyshev(m.xy, pos, 1e-8 * dp * dp), EVSM_POSITIVE_CUT * bleeding),
                   reduce_bleeding(chebyshev(m.zw, neg, 1e-8 * dn * dn), bleeding));
    } else if (kind == FILTER_MSM) {
        v = 1.0 - clamp(msm_intensity(m, z), 0.0, 1.0);
    } else {
        v = chebyshev(m.xy, z, 1e-7);
    }
    return reduce_bleeding(v, bleeding);
}

// The blockers of a region from its moments, as a lit share and one blocker
// depth (exact for two depths, blockers and P's: Yang et al. 2010's estimate):
// Chebyshev's bound is the lit share p, and E x = p t + (1 - p) x_b gives x_b.
// EVSM keeps no plain moments; its negative warp n = -exp(-c w) stands in (the
// positive's blockers vanish beside a receiver's e^c), unwarped after. MSM reads
// its four (msm_blockers).
float region_blockers(vec4 m, int kind, float z, out float zb) {
    if (kind == FILTER_MSM) return msm_blockers(m, z, zb);
    vec2 ms = m.xy;
    float t = z;
    float min_var = 1e-7;
    if (kind == FILTER_EVSM) {
        float cn = float(EVSM_NEGATIVE);
        t = -exp(-cn * (2.0 * z - 1.0));
        ms = m.zw;
        min_var = 1e-8 * cn * cn * t * t;
    }
    float lit = chebyshev(ms, t, min_var);
    float xb = (ms.x - lit * t) / max(1.0 - lit, 1e-6);
    if (kind == FILTER_EVSM) {
        xb = 0.5 - 0.5 * log(max(-xb, 1e-30)) / float(EVSM_NEGATIVE);
    }
    zb = clamp(xb, 0.0, z);
    return lit;
}

// The spread per axis (moment texels^2) of one bilinear read at mip level `level`
// of box-filtered levels over the prefilter's Gaussian of sigma
float read_spread(float level, float sigma) {
    return 0.25 * exp2(2.0 * level) + sigma * sigma;
}

// The direction of atlas uv in a point light's face `tile` (cube_ndc's st
// inverted, st = 2 (uv - tile.xy) / tile.zw - 1): st beyond [-1, 1] is a direction
// in a neighbouring face
vec3 cube_dir(vec4 tile, vec2 uv) {
    vec2 st = face_st(tile, uv);
    int face = int(tile.x * 3.0 + 0.5) + 3 * int(tile.y * 2.0 + 0.5);
    return face == 0 ? vec3(1.0, -st.y, -st.x)
         : face == 1 ? vec3(-1.0, -st.y, st.x)
         : face == 2 ? vec3(st.x, 1.0, st.y)
         : face == 3 ? vec3(st.x, -1.0, -st.y)
         : face == 4 ? vec3(st.x, -st.y, 1.0)
         : vec3(-st.x, -st.y, -1.0);
}

// The moments at atlas uv, mip level lod: a one-view slot's from its atlas, kept
// inside P's tile; a point light's (cube == 1) from its cube map, whose seamless
// filtering reads across a face's edge
vec4 moment_read(sampler2D mom, samplerCube mcube, int cube, vec2 uv, vec4 tile,
                 vec2 texel, float lod) {
    if (cube == 1) return textureLod(mcube, cube_dir(tile, uv), lod);
    return textureLod(mom, clamp_tile(uv, tile, texel * exp2(lod)), lod);
}

// light_cone's inverse: the linear depth at which the cone from a receiver at
// linear depth zr to the light's disc is c wide (uv of the atlas)
float cone_depth(int k, float zr, float c, vec4 tile) {
    float s = u_shadow_size[k].y * tile.z;
    return u_shadow_light[k].w > 0.5 ? s * zr / (c * zr + s) : zr - c / s;
}

// The moment depth of the receiver's tangent plane (screen_plane: sc.grad, in
// buffer depth per atlas uv) at offset o from P, biased as P's: what a read at
// sc.uv + o compares against (shadow_moments). Kept within the view's depth
// range: at a grazing angle the plane extrapolated a ring's width out passes the
// far plane (or its horizon, where the linear depth would turn negative)
float plane_moment_depth(int k, int cube, ShadowCoord sc, vec2 o) {
    float d = clamp(sc.z + dot(sc.grad, o), 0.0, 1.0);
    float sec = 1.0;
    if (cube == 1) {
        vec2 st = face_st(sc.tile, sc.uv + o);
        sec = sqrt(1.0 + dot(st, st));
    }
    return moment_depth(k, linear_depth(k, d) * sec) - 2e-4;
}

// The mean visibility of n moment reads at level lv on a ring of radius `ring`
// (atlas uv) about P, RING_TURN apart, each against the receiver's plane
// at its own offset (shadow_moments). n is a runtime count: a block of pixels
// where none needs a read skips the loop.
float ring_visibility(sampler2D mom, samplerCube mcube, int cube, int k, int kind,
                      ShadowCoord sc, vec2 texel, float ring, float lv, int n,
                      float bleeding) {
    float sum = 0.0;
    vec2 o = vec2(ring, 0.0);
    for (int i = 0; i < n; ++i) {
        vec4 m = moment_read(mom, mcube, cube, sc.uv + o, sc.tile, texel, lv);
        sum += moments_visibility(m, kind, plane_moment_depth(k, cube, sc, o), bleeding);
        o = RING_TURN * o;
    }
    return sum / float(max(n, 1));
}

// where the second visibility of shadow_moments takes its blocker: this share of
// the way from the blockers' estimate to the back face at P's texel. Measured
// (soft family, 1024 rays / twelve floating slabs, 128 rays), worst grain and
// slab bleed at 0.3, 0.35, 0.4: evsm 0.0189 / 0.032, 0.0196 / 0.016, 0.0206 /
// -; msm 0.0182 / 0.032, 0.0184 / 0.016, 0.0192 / 0.008; vsm 0.0177 / 0.040,
// 0.0186 / 0.016, 0.0195 / -; without it 0.0186, 0.0180, 0.0176 and slab bleed
// 0.143, 0.159, 0.175 (these without the fade of the second read; with it, at
// 0.35: 0.0197, 0.0185, 0.0188, the slabs' bleed 0.016)
#define MOMENT_BACK_SHARE 0.35
float shadow_moments(sampler2D mom, samplerCube mcube, sampler2D bnd, sampler2DShadow cmp,
                     int has_bounds, sampler2D braw, int has_back, int k, int kind, int cube,
                     ShadowCoord sc) {
    vec4 mp = u_shadow_moment[k];
    // a moment texel in atlas uv (a cube face's texels over the atlas's 3 x 2 tiles)
    vec2 texel = cube == 1 ? 1.0 / (vec2(textureSize(mcube, 0)) * vec2(3.0, 2.0))
                           : 1.0 / vec2(textureSize(mom, 0));
    float size = u_shadow_size[k].y;
    float zr = linear_depth(k, sc.z);
    // a point light's moments hold the distance from the light (moments.frag):
    // P's, and a blocker's depth along P's face axis from its distance (sec)
    float sec = 1.0;
    if (cube == 1) {
        vec2 st = face_st(sc.tile, sc.uv);
        sec = sqrt(1.0 + dot(st, st));
    }
    float z = moment_depth(k, zr * sec) - 2e-4;   // a little bias: moments are smooth
    float top = mp.z;
    // the footprint of the light on the near plane (uv of the atlas): the widest
    // region a blocker can be in
    float search = light_cone(k, zr, u_shadow_size[k].z, sc.tile);
    // lit or umbra from the depth bounds of the search region (the margin: the
    // prefilter's reach, u_shadow_moment.w buffer texels): no moment read
    float v = -1.0;
    if (has_bounds == 1 && size > 0.0) {
        float bt = float(textureSize(cmp, 0).x);   // buffer texels across
        float cone_unused;
        v = bounds_decide(bnd, cmp, k, sc, zr, search * bt + mp.w, mp.w, cone_unused);
    }
    // The reads, one per pass of two loops: with a light size, SEARCH_LEVELS
    // for the blockers' depth, then the visibility's at the level of the
    // penumbra's width; none where the bounds decided. llvmpipe runs a loop's
    // passes while any pixel of a block needs one (a loop whose count the
    // compiler cannot bound: RUNTIME_ONE), and every branch's body whatever the
    // pixels take: written as straight code, a decided pixel would pay for
    // every read.
    //   The blockers' depth: moments over the whole footprint dilute a small
    // blocker near P to nothing, so regions from the footprint down to 1/64 of
    // it are read, SEARCH_STEP octaves apart, and the finest that sees blockers
    // within their cone is used (a wider one mixes in the blockers of
    // neighbouring shadows). With three reads 3 octaves apart, an outer
    // penumbra's blockers were too few for one region and outside the cone of
    // the next, and it came out lit (on the soft-shadow family, msm's worst
    // pen_mae 0.067 -> 0.060, vsm's area 0.55 -> 0.83 at the low end).
    //   "Used" is a share, not a choice: each region claims a share of what the
    // finer ones left, fit x seen (1 where its level fits the cone of its
    // blockers and its lit share is below SEARCH_LIT.x, falling to 0 over
    // SEARCH_FIT_FADE octaves past the fit and as the lit share rises to
    // SEARCH_LIT.y), and the penumbra's width is the claims' mean in octaves
    // (log2 of the cone). As a choice (the first region whose lit share was below
    // 0.98 and that fitted) the width jumped by octaves where P crossed a
    // region's threshold (the example's pole: a bright notch beside its shadow,
    // and a hard edge where its outer penumbra's regions stopped finding
    // blockers and it turned lit; tests/test_moment_far_floor.py). What no
    // region claims is read as the choice read it: once, at level 0 (below).
    // The soft family (1024 rays), worst pen_mae / grain, vsm, evsm, msm: 0.036 /
    // 0.018 each with the choice (and five reads on the visibility's ring, the
    // moments' clamped linear depth); 0.034 / 0.016, 0.035 / 0.016, 0.034 / 0.016
    // now (with five reads: 0.035 / 0.017, 0.036 / 0.018, 0.035 / 0.017).
    int searches = (v < 0.0 && size > 0.0 ? SEARCH_LEVELS : 0) * RUNTIME_ONE;
    // a bilinear read at level L spans 2^(L+1) texels: a disc of diameter 2r
    // wants L = log2(r)
    float ls = clamp(log2(max(search / texel.x, 1.0)), 0.0, top);
    float rest = 1.0;      // the share the finer regions left
    float claimed = 0.0;   // the share the regions claimed
    float octaves = 0.0;   // the claims' sum of log2(cone / texel)
    // finest first, and no read once a region claims all that is left (a loop
    // on a runtime condition: a block of pixels stops once each has)
    for (int pass = 0; pass < searches && rest > 0.0; ++pass) {
        float lj = max(ls - SEARCH_STEP * float(SEARCH_LEVELS - 1 - pass), 0.0);
        vec4 mj = moment_read(mom, mcube, cube, sc.uv, sc.tile, texel, lj);
        float zbj;
        float lj_lit = region_blockers(mj, kind, z, zbj);
        // blockers at zbj reach P only from within the light's cone at that
        // depth: a region much wider than the cone sees blockers that are not
        // P's (the region fits where 2^lj <= max(2 cone, 2) texels)
        float cj = light_cone(k, zr, moment_linear(k, zbj) / sec, sc.tile) / texel.x;
        float fit = clamp((log2(max(2.0 * cj, 2.0)) - lj) / SEARCH_FIT_FADE + 0.5, 0.0, 1.0);
        float seen = clamp((SEARCH_LIT.y - lj_lit) / (SEARCH_LIT.y - SEARCH_LIT.x), 0.0, 1.0);
        float w = rest * fit * seen;
        octaves += w * log2(max(cj, 1.0 / 64.0));
        claimed += w;
        rest -= w;
    }
    // the penumbra's width picks the visibility's level; zb: the blockers' depth
    // that width stands for (the back faces' read below)
    bool found = claimed > 0.0;
    float lc = found ? octaves / claimed : 0.0;
    float lod = clamp(lc, 0.0, top);
    float zb = found ? moment_depth(k, cone_depth(k, zr, exp2(lc) * texel.x, sc.tile) * sec) : z;
    //   The visibility's read: the moments under a disc of the penumbra's
    // radius R (texels), as PCF's disc, whose straight-edge profile is the
    // reference's. One read at a level is a box of the level's texels, not
    // centred on P (an edge moved with P's place in the block: grain along
    // narrow penumbrae), and a Gaussian-like kernel of the disc's variance is
    // steeper in the middle of the penumbra and longer in its toes (too dark
    // on the umbra's side, too bright on the lit side). RING_READS reads on a
    // ring of radius 0.6 R, each of spread 0.3 R per axis (the level whose box
    // and bilinear tent, with the prefilter's sigma, have it), centred on P:
    // their straight-edge profile is within 0.0034 of the disc's in every
    // direction (mean |dV| over the penumbra, reads modelled as Gaussians; 0.005
    // for five reads, 0.014-0.021 for four on the axes at half the radius). A thin
    // caster's shadow (a line: the kernel's profile across it) ripples with the
    // ring's turn against the line by 1.2 % of its depth (five reads: 8 %,
    // streaks along the example's pole's far shadow, +-0.04 at 1280x720; six:
    // 3.4 %). Below a texel's radius, one read at level 0.
    float R = exp2(lod);
    float sr2 = 0.09 * R * R;   // each read's spread, texels^2 per axis
    float lv = clamp(0.5 * log2(max(4.0 * (sr2 - mp.y * mp.y), 1.0)), 0.0, top);
    float se2 = read_spread(lv, mp.y);   // what the level gives
    float ring = sqrt(max(2.0 * (0.27 * R * R - se2), 0.0)) * texel.x;
    // Each read is compared against the receiver's tangent plane at its own
    // offset (plane_moment_depth), not against P's depth: under a wide kernel a
    // receiver tilted in the light's view (a floor far from a low light, which
    // it sees at a grazing angle) has its own texels nearer the light than P on
    // one side of the ring, and the moments counted them as blockers (the
    // shadow example's pole: a lit floor beside the far end of its shadow read
    // 0.3-0.6, in blocks along the mip levels' edges). The visibility is the
    // mean of the reads' (for two depths, blockers and a receiver, the same as
    // one bound of their mean moments). Measured, vsm / evsm / msm: the example's
    // floor beside the pole's shadow, pixels 0.1 or more too dark 228 / 2374 /
    // 197 -> 78 / 670 / 31; the random family (floors at grazing angles, curved
    // receivers; benchmarks/soft_random.py) median / worst penumbra error 0.056 /
    // 0.218, 0.069 / 0.169, 0.054 / 0.182 -> 0.060 / 0.182, 0.058 / 0.156, 0.052 /
    // 0.187; the soft family's worst pen_mae 0.037 / 0.039 / 0.037 -> 0.036 /
    // 0.036 / 0.036, grain 0.019 / 0.020 / 0.019 -> 0.018 / 0.018 / 0.018. msm had
    // moved its query depth towards the light by the receiver's spread under
    // the whole kernel instead (its reconstruction counts the receiver's nearer
    // half as blockers); on top of the plane that made the random family's
    // worst scene (a spot light as low as its caster) 0.14 -> 0.30. Shifting
    // each read's moments to a common plane depth instead (one bound of their
    // mean) lost more there (evsm 0.10 -> 0.51: the plane extrapolated a ring's
    // width at a grazing angle). The cost: twelve floating slabs' worst bleed
    // 0.016 -> 0.032 / 0.016 / 0.024 (one scene: 4 / 2 / 3 of its 124 umbra
    // pixels, 2 before); cutting the bleeding of the reads' mean instead of
    // each read's kept 0.016 but took evsm's grain on the soft family to 0.021.
    int visibility = (v < 0.0 ? (lod > 0.0 ? RING_READS : 1) : 0) * RUNTIME_ONE;
    float vf = ring_visibility(mom, mcube, cube, k, kind, sc, texel, ring, lv, visibility, mp.x);
    if (v >= 0.0) return v;
    //   A thick caster's far side (SHADOW_BACK_k: the casters' back faces' depth
    // buffer). The moments hold its near side: of a box floating under a large
    // light, the top, not the lower edge that casts the umbra's inner edge where
    // the light's rim reaches past a side, and the kernel sized by the top lit
    // part of the umbra (twelve floating slabs: 0.14-0.18 of the umbra above 0.2;
    // the soft family's floating box 0.016-0.018). Where the back face at P's own
    // texel lies between the blockers and P, the visibility is read a second time
    // with the kernel of a blocker MOMENT_BACK_SHARE of the way to it, and P takes
    // the smaller: RING_READS more reads, only where the first is between 0.02 and 0.6
    // (a loop a block of pixels skips when none needs it). The moments cannot slice off the
    // caster's near part as PCSS's step 4 does (shadow_map.glsl), so the share is
    // small: a larger one darkens the inner penumbrae of resting curved casters.
    float zbb = z;
    if (has_back == 1) {
        float db = textureLod(braw, sc.uv, 0.0).r;
        if (db < sc.depth) zbb = moment_depth(k, linear_depth(k, db) * sec);
    }
    float zs = mix(zb, zbb, MOMENT_BACK_SHARE);
    float ws = light_cone(k, zr, moment_linear(k, zs) / sec, sc.tile);
    float lods = clamp(log2(max(ws / texel.x, 1.0)), 0.0, top);
    int second = (found && zbb > zb && zbb < z && lods < lod - 0.075 && vf > 0.02 && vf < 0.6 ? RING_READS : 0) * RUNTIME_ONE;
    float Rs = exp2(lods);
    float sr2s = 0.09 * Rs * Rs;
    float lvs = clamp(0.5 * log2(max(4.0 * (sr2s - mp.y * mp.y), 1.0)), 0.0, top);
    float se2s = read_spread(lvs, mp.y);
    float rings = sqrt(max(2.0 * (0.27 * Rs * Rs - se2s), 0.0)) * texel.x;
    float vs = ring_visibility(mom, mcube, cube, k, kind, sc, texel, rings, lvs, second, mp.x);
    if (second > 0) {
        // faded in from 0.02 to 0.05 and out from 0.5 to 0.6, and in as its kernel
        // shrinks from 0.075 to 0.225 octaves below the first's (it was cut off
        // at 0.15): no step where it starts
        float w = clamp((vf - 0.02) / 0.03, 0.0, 1.0) * clamp((0.6 - vf) / 0.1, 0.0, 1.0)
                * clamp((lod - lods - 0.075) / 0.15, 0.0, 1.0);
        vf = mix(vf, min(vf, vs), w);
    }
    // What no region claimed (1 - claimed: P's blockers too few for every region
    // that fits their cone, the outer penumbra's toe, or none at all) is read as
    // the choice read it: once, at level 0, against P's depth (a contact shadow
    // whose cone no region fits shows there). One read more where a block of
    // pixels has a claim below 1 and a kernel wider than a texel.
    int plain = (v < 0.0 && claimed < 1.0 && lod > 0.0 ? 1 : 0) * RUNTIME_ONE;
    float v0 = ring_visibility(mom, mcube, cube, k, kind, sc, texel, 0.0, 0.0, plain, mp.x);
    if (plain > 0) vf = mix(v0, vf, claimed);
    return vf;
}
