// shadows.glsl -- visibility of light i from the point P, in [0, 1].
// This is the plug point of the shadow techniques (the shadow issue): each
// technique provides light_visibility() under its own define. Without one,
// every point sees every light.
#ifndef USE_SHADOWS
float light_visibility(int i, vec3 P, vec3 N) {
    return 1.0;
}
#endif
