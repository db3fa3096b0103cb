// material.glsl -- the surface a fragment shows, before lighting.
// Reads: v_normal, v_uv, v_world; u_diffuse, u_specular, u_ambient_reflectance,
//        u_shininess, u_double_sided; u_diffuse_map when HAS_DIFFUSE_MAP;
//        v_color (linear vertex colour, mesh.vert) when HAS_VERTEX_COLOR.
// Writes: a Surface (linear albedo, specular colour, unit shading normal).
// With HAS_NORMAL_MAP the shading normal comes from normal_map.glsl.
uniform vec3 u_diffuse;              // linear
uniform vec3 u_specular;             // linear
uniform vec3 u_ambient_reflectance;  // linear
uniform float u_shininess;
uniform bool u_double_sided;
#ifdef HAS_DIFFUSE_MAP
uniform sampler2D u_diffuse_map;     // sRGB texture: sampled as linear
#endif
#ifdef HAS_VERTEX_COLOR
in vec4 v_color;
#endif
#ifdef HAS_NORMAL_MAP
#include "normal_map.glsl"
#endif

struct Surface {
    vec3 albedo;
    vec3 ambient;
    vec3 specular;
    float shininess;
    vec3 normal;     // unit, facing the viewer's side when double sided
};

Surface material_surface(vec3 geometric_normal) {
    Surface s;
    vec3 kd = u_diffuse;
    vec3 ka = u_ambient_reflectance;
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
    s.specular = u_specular;
    s.shininess = u_shininess;
#ifdef HAS_NORMAL_MAP
    vec3 n = normal_from_map(normalize(geometric_normal));
#else
    vec3 n = normalize(geometric_normal);
#endif
    // a back face seen on a double-sided material: the surface turned over (a
    // mapped bump becomes a dent, as on the back of an embossed sheet)
    if (u_double_sided && !gl_FrontFacing) n = -n;
    s.normal = n;
    return s;
}
