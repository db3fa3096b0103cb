// core/aov.frag -- arbitrary output variables, one sample per pixel, float targets:
//   0: linear view-space depth (-z in eye space), 1: world normal (unit, the
//   shading normal), 2: linear albedo, 3: world position (for the ray-traced
//   references) and, in alpha, the object's index in scene.objects + 1 (the
//   `id` AOV; 0 where nothing was drawn). Reads: v_world, v_view_depth; the
//   surface (core/material.glsl).
in vec3 v_world;
in float v_view_depth;

layout(location = 0) out float out_depth;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out vec4 out_albedo;
layout(location = 3) out vec4 out_position;

#include "core/material.glsl"

void main() {
    Surface s = material_surface(v_normal);
    out_depth = v_view_depth;
    out_normal = vec4(s.normal, 1.0);
    out_albedo = vec4(s.albedo, 1.0);
    out_position = vec4(v_world, float(object_index() + 1));
}
