// shadows/moments.frag -- a moment shadow map from a depth buffer: per moment
// texel, the moments of the normalized linear light depth z in [0, 1] of the
// depth texels it covers (averaged: the moment map may be smaller), per tile of
// a point light's atlas. MOMENT_KIND: FILTER_VSM (z, z^2), FILTER_EVSM
// (exp(c+ z'), its square, -exp(-c- z'), its square; z' = 2z - 1, Lauritzen
// et al. 2008), FILTER_MSM (z, z^2, z^3, z^4; Peters and Klein 2015).
// Reads: u_depth (the shadow buffer, raw depth), u_tiles (atlas tiles across and
// down), u_ratio (depth texels per moment texel), u_range (near, far, perspective),
// u_moment_range ((a, b, x0): z = a - b / (x - x0) of the linear depth x, 0 at
// the nearest caster, 1 at the far plane: techniques/shadows/moments.py's
// depth_map; a perspective view's buffer depth, affine in uv over a plane).
// A point light's six tiles (u_tiles 3 x 2) keep the distance from the light
// instead of the depth along their face's axis (lin * sqrt(1 + s^2 + t^2), st in
// [-1, 1] across the face): the moments are read across the faces' edges
// (moments.glsl), and a texel's depth along one face's axis is not P's along
// another's.
uniform sampler2D u_depth;
uniform vec2 u_tiles;
uniform float u_ratio;
uniform vec3 u_range;
uniform vec3 u_moment_range;   // (a, b, x0) of z = a - b / (x - x0)
out vec4 out_moments;

float normalized_depth(float d, float sec) {
    float near = u_range.x, far = u_range.y;
    float lin = u_range.z > 0.5
        ? 2.0 * near * far / (far + near - (d * 2.0 - 1.0) * (far - near))
        : near + d * (far - near);
    lin *= sec;
    return clamp(u_moment_range.x - u_moment_range.y / max(lin - u_moment_range.z, 1e-30),
                 0.0, 1.0);
}

vec4 moments_of(float z) {
#if MOMENT_KIND == FILTER_EVSM
    float w = 2.0 * z - 1.0;
    float pos = exp(float(EVSM_POSITIVE) * w);
    float neg = -exp(-float(EVSM_NEGATIVE) * w);
    return vec4(pos, pos * pos, neg, neg * neg);
#elif MOMENT_KIND == FILTER_MSM
    float z2 = z * z;
    return vec4(z, z2, z2 * z, z2 * z2);
#else
    return vec4(z, z * z, 0.0, 0.0);
#endif
}

void main() {
    ivec2 dsize = textureSize(u_depth, 0);
    ivec2 tile_size = ivec2(vec2(dsize) / u_tiles);
    ivec2 m = ivec2(gl_FragCoord.xy);
    ivec2 msize = ivec2(vec2(tile_size) / u_ratio + 0.5);
    ivec2 tile = m / msize;
    ivec2 local = m - tile * msize;
    int n = max(int(ceil(u_ratio)), 1);
    vec4 sum = vec4(0.0);
    for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
            ivec2 d = ivec2((vec2(local) + (vec2(x, y) + 0.5) / float(n)) * u_ratio);
            d = clamp(d, ivec2(0), tile_size - 1);
            vec2 st = (vec2(d) + 0.5) / vec2(tile_size) * 2.0 - 1.0;
            float sec = u_tiles.x > 1.5 ? sqrt(1.0 + dot(st, st)) : 1.0;
            d += tile * tile_size;
            sum += moments_of(normalized_depth(texelFetch(u_depth, d, 0).r, sec));
        }
    }
    out_moments = sum / float(n * n);
}
