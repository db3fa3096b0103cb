// core/no_shadows.glsl -- the `visibility` plug's default: every light is visible.
float light_visibility(int i, vec3 P, vec3 N) {
    return 1.0;
}
