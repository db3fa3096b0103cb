// screen_visibility.glsl -- per-pixel light visibility computed outside this
// pass, read at the fragment's own pixel: channel m of u_screen_vis holds the
// visibility of the m-th such light (up to 4).
//  - planar (projective) shadows: the shadow polygons, casters flattened onto
//    the receiver's plane by the lecture's matrix M = (p.L) I - L p^T, are
//    rasterized from the camera into this texture (cleared to 1, written 0),
//    only where the receiver is and each pixel once: the stencil's role in
//    the classic version. Only the receiver reads them (u_screen_vis_mask).
//  - ray-traced visibility (Embree, on the CPU) for exact stills.
// u_screen_vis_mask: bit m set when the current draw uses channel m.
uniform sampler2D u_screen_vis;
uniform int u_screen_vis_mask;

float screen_visibility(int m) {
    if (((u_screen_vis_mask >> m) & 1) == 0) return 1.0;
    return texelFetch(u_screen_vis, ivec2(gl_FragCoord.xy), 0)[m];
}
