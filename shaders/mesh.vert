#version 430 core
// Meshes of the renderer (runtime/gpu/src/renderer.cpp): the character straight from a vertex
// buffer in the Deformer's output layout (position, normal), overlays from TriangleMesh uploads.
// Lighting happens in view space so the lights turn with the camera and always face the viewer.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_heat;  // 0..1 displacement magnitude, negative where none

uniform mat4 u_view;
uniform mat4 u_projection;
uniform mat4 u_model;  // the character's coordinates to the world's (a rotation)
// Identity, or for the ground shadow the projection onto the ground plane along the light.
uniform mat4 u_flatten;

out vec3 v_position_view;
out vec3 v_normal_view;
out float v_heat;

void main() {
    const vec4 view_position = u_view * (u_flatten * (u_model * vec4(a_position, 1.0)));
    v_position_view = view_position.xyz;
    v_normal_view = mat3(u_view) * (mat3(u_model) * a_normal);
    v_heat = a_heat;
    gl_Position = u_projection * view_position;
}
