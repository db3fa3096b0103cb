// core/fxaa_luma.frag -- FXAA's first pass: the resolved frame's perceptual luma
// (the square root of linear luminance, close to sRGB's curve) into an 8-bit
// texture, so that the edge search reads one channel without sRGB decoding.
uniform sampler2D u_color;
out vec4 frag_luma;

void main() {
    vec3 c = texelFetch(u_color, ivec2(gl_FragCoord.xy), 0).rgb;
    frag_luma = vec4(sqrt(dot(c, vec3(0.2126, 0.7152, 0.0722))), 0.0, 0.0, 1.0);
}
