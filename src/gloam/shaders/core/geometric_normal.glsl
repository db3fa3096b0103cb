// core/geometric_normal.glsl -- the `normal` plug's default: shade with the
// interpolated geometric normal.
vec3 shading_normal(vec3 N) {
    return N;
}
