// envmap/envmap.glsl -- environment mapping: the lecture's cube maps, OpenGL's
// sphere maps and Blinn and Newell's lat-long maps, sampled by a world direction
// (gloam.techniques.envmap.mapping has the same functions in numpy).
// ENV_KIND: ENV_CUBE (u_env_cube), ENV_SPHERE (u_env_2d, view dependent: the
// direction is taken to eye space, GL_SPHERE_MAP), ENV_EQUIRECT (u_env_2d).
// Plugged by envmap/env_material.glsl (reflective materials) and
// envmap/env_sky.glsl (the skybox).
// u_env_rotation: world -> map (the environment's rotation about +Y);
// u_env_intensity multiplies; lod: mip level (0 sharp .. u_env_max_lod).
//   env_sample(d, lod):           at the level given (the probe: conversions, tests)
//   env_sample_pixel(d, min_lod): filtered over the pixel's footprint, at least at
//                                 level min_lod (materials, the skybox). It takes
//                                 dFdx/dFdy: call it in uniform control flow.
//
// The pixel's footprint, for sphere and lat-long maps. Their (s, t) is
// discontinuous or singular where the direction is smooth: the sphere map's
// whole rim circle is the one direction -Z (eye space), the lat-long map wraps
// at u = 0/1 and pinches at its poles. A fixed level aliases there (near -Z
// neighbouring pixels read unrelated rim texels: the seam and moire of a glass
// sphere through a sphere map), and texture()'s own derivatives of (s, t) are
// huge or jump across the image between the pixels of a 2x2 quad. So the
// derivatives are taken of the unit direction n, which is smooth, before the
// mapping, and carried to texels through each layout's Jacobian d(s, t)/dn.
// Near a singular point the footprint is a long thin ellipse in the image
// (along the sphere map's rim, along a lat-long row): one mip lookup at the
// level of its long side would also blur across it, far into the disc or up to
// the pole, so the long side is cut into up to ENV_MAX_TAPS directions, each
// read at the level of its own footprint (anisotropic filtering done by hand:
// GL_TEXTURE_MAX_ANISOTROPY is an extension, and llvmpipe's, Mesa 22.3, returned
// scattered wrong texels with textureGrad). No tap blurs more than ENV_MAX_BLUR
// levels past the short side: right at a singular point every tap's footprint
// would reach the coarsest level, the whole map's average (an HDR's sun in it,
// a bright dot at a lat-long pole); there the long side is under-filtered
// instead, in a pixel or two where all directions are close to the same one.
// Coarse levels at the sphere map's rim hold only directions around -Z because
// gpu.py carries the rim outwards before the mipmaps are built (pad_sphere_rim).
// A material's roughness is the lowest level (a blur at least that wide).
// Cube maps keep the level they are given: no seam or singular point (seamless
// cube filtering), and their sampling is pinned by tests.
#if ENV_KIND == ENV_CUBE
uniform samplerCube u_env_cube;
#else
uniform sampler2D u_env_2d;
#endif
uniform mat3 u_env_rotation;
uniform mat3 u_env_view;        // sphere maps: world -> eye rotation
uniform float u_env_intensity;
uniform float u_env_max_lod;

const float ENV_PI = 3.14159265358979;
const int ENV_MAX_TAPS = 8;     // taps along a footprint's long side, at most
const float ENV_MAX_BLUR = 2.0; // levels a tap may blur past the short side's level

// direction (any length) -> the map's frame: eye space for sphere maps
vec3 env_map_dir(vec3 d_world) {
#if ENV_KIND == ENV_SPHERE
    return u_env_view * (u_env_rotation * d_world);
#else
    return u_env_rotation * d_world;
#endif
}

#if ENV_KIND == ENV_SPHERE
// GL_SPHERE_MAP (docs/conventions.md), r a unit eye-space direction:
// m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), (s, t) = r.xy / m + 1/2; at r = -Z (m = 0)
// every rim point is right: take the top one.
vec2 env_sphere_st(vec3 r) {
    float m = 2.0 * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0));
    return m > 1e-6 ? r.xy / m + 0.5 : vec2(0.5, 1.0);
}
// d(s, t) for a step dr of r: d(r.xy / m) = (dr.xy - r.xy dm / m) / m, with
// dm = 4 (r + Z).dr / m. Near the rim (m -> 0) a step along it grows like 1 / m,
// one across it shrinks like m (the map keeps area: |det| = 1/16).
vec2 env_sphere_dst(vec3 r, vec3 dr) {
    float m = max(2.0 * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0)), 1e-6);
    float dm = 4.0 * dot(r + vec3(0.0, 0.0, 1.0), dr) / m;
    return (dr.xy - r.xy * (dm / m)) / m;
}
#elif ENV_KIND == ENV_EQUIRECT
// lat-long, n unit: u = 1/2 + atan(x, -z) / 2 pi, v = 1/2 - asin(y) / pi (0 at the
// top), returned as texture coordinates (u, 1 - v): rows are uploaded bottom-up.
vec2 env_equirect_uv(vec3 n) {
    float u = 0.5 + atan(n.x, -n.z) / (2.0 * ENV_PI);
    float v = 0.5 - asin(clamp(n.y, -1.0, 1.0)) / ENV_PI;
    return vec2(u, 1.0 - v);
}
// d(u, 1 - v) for a step dn: du = (x dz - z dx) / (2 pi (x^2 + z^2)) has no jump at
// u = 0/1 and grows like 1 / cos(latitude) towards the poles; dv = d(latitude) / pi.
vec2 env_equirect_duv(vec3 n, vec3 dn) {
    float q = max(n.x * n.x + n.z * n.z, 1e-12);
    return vec2((n.x * dn.z - n.z * dn.x) / (2.0 * ENV_PI * q), dn.y / (ENV_PI * sqrt(q)));
}
#endif

// unit direction n in the map's frame -> the map at level lod (before intensity)
vec3 env_lookup(vec3 n, float lod) {
#if ENV_KIND == ENV_CUBE
    return textureLod(u_env_cube, n, lod).rgb;
#elif ENV_KIND == ENV_SPHERE
    return textureLod(u_env_2d, env_sphere_st(n), lod).rgb;
#else
    return textureLod(u_env_2d, env_equirect_uv(n), lod).rgb;
#endif
}

vec3 env_sample(vec3 d_world, float lod) {
    return env_lookup(normalize(env_map_dir(d_world)), lod) * u_env_intensity;
}

#if ENV_KIND == ENV_CUBE
vec3 env_sample_pixel(vec3 d_world, float min_lod) {
    return env_sample(d_world, min_lod);
}
#else
// the image step, in texels, of a direction step dn at n: J(n) dn
vec2 env_texel_step(vec3 n, vec3 dn) {
#if ENV_KIND == ENV_SPHERE
    return vec2(textureSize(u_env_2d, 0)) * env_sphere_dst(n, dn);
#else
    return vec2(textureSize(u_env_2d, 0)) * env_equirect_duv(n, dn);
#endif
}

// The footprint's axes (Heckbert's ellipse, 1989): the singular vectors of the
// texel-space Jacobian [J nx, J ny] of a pixel. major / minor: the direction steps
// along the long and short axes, hi / lo: their lengths in texels. (OpenGL's rule
// takes the lengths of J nx and J ny instead; where the footprint is sheared
// against the screen's axes, as everywhere around the sphere map's singular
// point except on its vertical and horizontal, both are long, and the level and
// the taps would change abruptly at those lines.)
void env_footprint(vec3 n, vec3 nx, vec3 ny, out vec3 major, out vec3 minor,
                   out float hi, out float lo) {
    vec2 gx = env_texel_step(n, nx), gy = env_texel_step(n, ny);
    float p = dot(gx, gx), r = dot(gy, gy), q = dot(gx, gy);
    float h = 0.5 * (p - r), d = sqrt(h * h + q * q);
    hi = sqrt(0.5 * (p + r) + d);
    lo = sqrt(max(0.5 * (p + r) - d, 0.0));
    vec2 v = h >= 0.0 ? vec2(h + d, q) : vec2(q, d - h);   // eigenvector of the larger
    v = dot(v, v) > 0.0 ? normalize(v) : vec2(1.0, 0.0);   // (isotropic: any)
    major = v.x * nx + v.y * ny;
    minor = v.x * ny - v.y * nx;
}

// One lookup at the level of the footprint's long side would blur across it as
// well (into the disc, up to the pole): the long side is cut into `taps` steps of
// at most twice max(short side, 1 texel) (up to 2:1 one lookup is blur enough),
// each tap read at the level of its own footprint, at most ENV_MAX_BLUR levels
// above the short side's (see the header).
vec3 env_sample_pixel(vec3 d_world, float min_lod) {
    vec3 n = normalize(env_map_dir(d_world));   // the map's frame is a rotation,
    vec3 nx = dFdx(n), ny = dFdy(n);            // so derivatives commute with it
    vec3 major, minor;
    float hi, lo;
    env_footprint(n, nx, ny, major, minor, hi, lo);
    if (log2(max(hi, 1e-8)) <= min_lod)         // the roughness blurs more anyway
        return env_lookup(n, min_lod) * u_env_intensity;
    int taps = int(clamp(ceil(0.5 * hi / max(lo, 1.0)), 1.0, float(ENV_MAX_TAPS)));
    float top = log2(max(lo, 1.0)) + ENV_MAX_BLUR;
    vec3 step = major / float(taps);
    vec3 sum = vec3(0.0);
    for (int i = 0; i < taps; ++i) {   // the taps' centres span the pixel, -1/2 .. 1/2
        vec3 ni = normalize(n + (float(i) + 0.5 - 0.5 * float(taps)) * step);
        float texels = max(length(env_texel_step(ni, step)), length(env_texel_step(ni, minor)));
        float lod = clamp(log2(max(texels, 1e-8)), 0.0, min(top, u_env_max_lod));
        sum += env_lookup(ni, max(lod, min_lod));
    }
    return sum / float(taps) * u_env_intensity;
}
#endif
