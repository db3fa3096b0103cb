// core/bare.frag -- one flat colour, no lighting: the fill-rate floor the benchmark
// compares the lit pass against. Reads: the object record (core/object.glsl).
#include "core/object.glsl"
out vec4 frag_color;
void main() {
    frag_color = vec4(o_diffuse.rgb, 1.0);
}
