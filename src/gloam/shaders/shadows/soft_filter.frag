// shadows/soft_filter.frag -- one axis of the screen-space filter of stochastic
// shadow visibility (techniques/shadows/filtered.py): a cross-bilateral Gaussian
// per channel, run along x and then along y.
//
// Each channel m holds one light's visibility, computed with a few turned,
// jittered taps per pixel: unbiased but grainy. Neighbours on the same surface
// average that grain away. Weights of the neighbour q at offset o pixels:
//   spread    a biweight of sigma_m (see BIWEIGHT_REACH), sigma_m = min(u_sigma.x * r_m, u_sigma.y),
//             r_m the light's filter kernel radius in pixels at the centre: a
//             penumbra's own width scales the blur, so a contact shadow, whose
//             kernel is a pixel wide, stays sharp;
//   plane     (1 - (d / (3 pixel))^2)^2, d the distance of q's surface point to
//             the centre's tangent plane, pixel the world size of a pixel there;
//   normal    max(N_c . N_q, 0)^8.
// No neighbour on another surface (a caster's silhouette, the background, a
// crease) takes part, so the filter never bleeds a shadow across an edge.
// Reads: u_vis (RGBA: channels), u_radius (RGBA: r_m), u_geom (x: view depth,
// 0 = no surface; yzw: view-space unit normal), u_axis, u_ray (1/P[0][0],
// 1/P[1][1] of the projection), u_ortho, u_size (the image), u_sigma.
uniform sampler2D u_vis;
uniform sampler2D u_radius;
uniform sampler2D u_geom;
uniform ivec2 u_axis;
uniform vec2 u_ray;
uniform bool u_ortho;
uniform vec2 u_size;
uniform vec2 u_sigma;

out vec4 frag_color;

#define SOFT_FILTER_REACH 4
// the biweight (1 - (o / R)^2)^2, R = 2.65 sigma, has the spread of a Gaussian of
// sigma: the same kernel without an exp per tap and channel (llvmpipe pays for
// each)
#define BIWEIGHT_REACH 2.65

vec3 view_position(ivec2 p, float depth) {
    vec2 ndc = (vec2(p) + 0.5) / u_size * 2.0 - 1.0;
    vec2 xy = ndc * u_ray * (u_ortho ? 1.0 : depth);
    return vec3(xy, -depth);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(u_vis, p, 0);
    vec4 g = texelFetch(u_geom, p, 0);
    if (g.x <= 0.0) {   // no surface
        frag_color = centre;
        return;
    }
    vec3 Pc = view_position(p, g.x);
    vec3 Nc = g.yzw;
    float pixel = 2.0 * u_ray.y * (u_ortho ? 1.0 : g.x) / u_size.y;
    float inv_tol = 1.0 / (1.5 * pixel);
    vec4 rc = texelFetch(u_radius, p, 0);
    ivec2 hi = ivec2(u_size) - 1;
    // no kernel here nor at the reach's two ends (a lit pixel beside a penumbra
    // still gathers from it): nothing to filter. llvmpipe skips the loop below
    // only when every pixel of its block has left.
    ivec2 far = SOFT_FILTER_REACH * u_axis;
    vec4 ends = max(texelFetch(u_radius, clamp(p - far, ivec2(0), hi), 0),
                    texelFetch(u_radius, clamp(p + far, ivec2(0), hi), 0));
    vec4 any_r = max(rc, ends);
    if (max(max(any_r.x, any_r.y), max(any_r.z, any_r.w)) <= 0.0) {
        frag_color = centre;
        return;
    }
    vec4 sum = centre;
    vec4 wsum = vec4(1.0);
    for (int o = 1; o <= SOFT_FILTER_REACH; ++o) {
        for (int side = -1; side <= 1; side += 2) {
            ivec2 q = clamp(p + side * o * u_axis, ivec2(0), hi);
            vec4 r = max(rc, texelFetch(u_radius, q, 0));
            vec4 sigma = max(min(u_sigma.x * r, vec4(u_sigma.y)), vec4(0.2));
            vec4 x = float(o) / (BIWEIGHT_REACH * sigma);
            vec4 gauss = max(1.0 - x * x, 0.0);
            gauss *= gauss;
            vec4 gq = texelFetch(u_geom, q, 0);
            float d = dot(Nc, view_position(q, gq.x) - Pc) * inv_tol;
            float nn = max(dot(Nc, gq.yzw), 0.0);
            nn *= nn;
            nn *= nn;
            float pw = max(1.0 - 0.25 * d * d, 0.0);
            float w = gq.x > 0.0 ? pw * pw * nn * nn : 0.0;
            vec4 wv = w * gauss;
            sum += wv * texelFetch(u_vis, q, 0);
            wsum += wv;
        }
    }
    frag_color = sum / wsum;
}
