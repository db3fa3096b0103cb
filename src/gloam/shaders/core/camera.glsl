// core/camera.glsl -- the camera's uniforms, for any chunk that needs the eye
// (included as often as needed: guarded).
#ifndef GLOAM_CAMERA_GLSL
#define GLOAM_CAMERA_GLSL
uniform vec3 u_eye;           // camera position, world
uniform bool u_ortho;         // orthographic camera: rays share the direction u_view_dir
uniform vec3 u_view_dir;      // unit camera forward, world
#endif
