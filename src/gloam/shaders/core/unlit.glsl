// core/unlit.glsl -- the `shade` plug's default (no lighting feature): the albedo.
vec3 shade(Surface s, vec3 P, vec3 V) {
    return s.albedo;
}
