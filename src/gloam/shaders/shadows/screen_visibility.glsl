// shadows/screen_visibility.glsl -- per-pixel light visibility computed outside
// this pass, read at the fragment's own pixel: channel m of u_screen_vis holds the
// visibility of the m-th such light (up to MAX_SCREEN_LIGHTS).
//  - planar (projective) shadows: the shadow polygons, casters flattened onto
//    the receiver's plane by the lecture's matrix M = (p.L) I - L p^T, are
//    rasterized from the camera into this texture (cleared to 1, written 0),
//    only where the receiver is and each pixel once: the stencil's role in
//    the classic version. Only the receiver reads them.
//  - ray-traced visibility (Embree, on the CPU) for exact stills: every surface.
// Reads: u_screen_vis, u_screen_receiver (per channel the object index that reads
// it, -1 for every object), the object's index (core/object.glsl).
uniform sampler2D u_screen_vis;
uniform ivec4 u_screen_receiver;

float screen_visibility(int m) {
    int r = u_screen_receiver[m];
    if (r >= 0 && r != object_index()) return 1.0;
    return texelFetch(u_screen_vis, ivec2(gl_FragCoord.xy), 0)[m];
}
