// shadows/planar_shadow.frag -- writes the shadow value into the visibility channel the
// colour mask leaves open: every covered pixel gets the same value, so faces that
// overlap darken it once.
uniform float u_shadow_value;   // 1 - darkness
out vec4 frag_color;

void main() {
    frag_color = vec4(u_shadow_value);
}
