// core/material.glsl -- the surface a fragment shows, before lighting.
// Reads:  v_normal, v_uv (core/mesh.vert), the object record (core/object.glsl);
//         u_diffuse_map when HAS_DIFFUSE_MAP; v_color (linear vertex colour,
//         mesh.vert's in_color) when HAS_VERTEX_COLOR.
// Writes: a Surface (linear albedo, ambient and specular colours, unit shading
//         normal). The `normal` plug (default: the geometric normal) gives the
//         shading normal; a double-sided surface seen from behind turns it over.
in vec3 v_normal;
in vec2 v_uv;
#include "core/object.glsl"
#ifdef HAS_DIFFUSE_MAP
uniform sampler2D u_diffuse_map;     // sRGB texture: sampled as linear
#endif
#ifdef HAS_VERTEX_COLOR
in vec4 v_color;
#endif

struct Surface {
    vec3 albedo;
    vec3 ambient;
    vec3 specular;
    float shininess;
    vec3 normal;     // unit, facing the viewer's side when double sided
    vec3 geometric;  // the interpolated geometric normal (world, not normalized):
                     // shadow offsets use it
};

#plug normal

Surface material_surface(vec3 geometric_normal) {
    Surface s;
    vec3 kd = o_diffuse.rgb;
    vec3 ka = o_ambient.rgb;
#ifdef HAS_DIFFUSE_MAP
    vec3 tex = texture(u_diffuse_map, v_uv).rgb;
    kd *= tex;
    ka *= tex;
#endif
#ifdef HAS_VERTEX_COLOR
    kd *= v_color.rgb;
    ka *= v_color.rgb;
#endif
    s.albedo = kd;
    s.ambient = ka;
    s.specular = o_specular.rgb;
    s.shininess = o_diffuse.a;
    vec3 n = shading_normal(normalize(geometric_normal));
    // a back face seen on a double-sided material: the surface turned over (a
    // mapped bump becomes a dent, as on the back of an embossed sheet)
    if (object_flag(OBJECT_DOUBLE_SIDED) && !gl_FrontFacing) n = -n;
    s.normal = n;
    s.geometric = geometric_normal;
    return s;
}
