// core/object.glsl -- the drawn object's record in the fragment stage (flat,
// from core/object_vertex.glsl): material colours (linear), shininess, flags
// (OBJECT_DOUBLE_SIDED, OBJECT_RECEIVE_SHADOWS, OBJECT_FOG), its index in
// scene.objects, and its normal-map scale and green sign.
flat in vec4 o_diffuse;    // rgb: diffuse reflectance, a: shininess
flat in vec4 o_ambient;    // rgb: ambient reflectance, a: flags
flat in vec4 o_specular;   // rgb: specular reflectance, a: object index
flat in vec4 o_extra;      // x: normal scale, y: normal green (+1 / -1), z: handedness

bool object_flag(int bit) {
    return (int(o_ambient.a) & bit) != 0;
}

int object_index() {
    return int(o_specular.a + 0.5);
}
