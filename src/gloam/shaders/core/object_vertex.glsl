// core/object_vertex.glsl -- the per-object record, read per instance (one
// 128-byte record per drawn object, gloam.core.table), for every mesh pass.
// Reads:  i_model0..3 (world matrix columns), i_diffuse (linear rgb, shininess),
//         i_ambient (linear rgb, flags OBJECT_*), i_specular (linear rgb, object
//         index), i_extra (normal scale, normal green sign, handedness, unused).
// Writes: g_model, g_normal_matrix (globals of the vertex stage) and the flat
//         o_* outputs the fragment stage reads (core/object.glsl).
in vec4 i_model0;
in vec4 i_model1;
in vec4 i_model2;
in vec4 i_model3;
in vec4 i_diffuse;
in vec4 i_ambient;
in vec4 i_specular;
in vec4 i_extra;
flat out vec4 o_diffuse;
flat out vec4 o_ambient;
flat out vec4 o_specular;
flat out vec4 o_extra;

mat4 g_model;
mat3 g_normal_matrix;

void object_setup() {
    g_model = mat4(i_model0, i_model1, i_model2, i_model3);
    mat3 m = mat3(g_model);
    // the inverse transpose up to a positive factor (1 / |det|): the cofactor
    // matrix, times the sign of the determinant (i_extra.z, -1 when mirrored)
    g_normal_matrix = mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])) * i_extra.z;
    o_diffuse = i_diffuse;
    o_ambient = i_ambient;
    o_specular = i_specular;
    o_extra = i_extra;
}
