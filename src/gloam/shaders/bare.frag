// bare.frag -- one flat colour, no lighting: the fill-rate floor the benchmark
// compares the lit pass against.
uniform vec3 u_diffuse;
out vec4 frag_color;
void main() {
    frag_color = vec4(u_diffuse, 1.0);
}
