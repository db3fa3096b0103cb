// core/depth.frag -- the shadow-buffer pass: only depth is written (the lecture's
// "position a camera at the light source, rasterize each face, keep the
// closest depth"). Slope-scaled bias comes from glPolygonOffset in this pass.
void main() {
}
