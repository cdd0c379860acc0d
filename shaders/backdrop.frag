#version 430 core
// A sky gradient and a ground plane (y = u_ground_height) that fades out around the character:
// each pixel's view ray is intersected with the plane.
in vec2 v_ndc;

uniform mat4 u_inverse_view_projection;
uniform float u_ground_height;
uniform vec3 u_ground_center;  // where the ground is brightest
uniform float u_ground_radius;  // where it has faded into the sky

out vec4 o_color;

void main() {
    const vec4 near_point = u_inverse_view_projection * vec4(v_ndc, -1.0, 1.0);
    const vec4 far_point = u_inverse_view_projection * vec4(v_ndc, 1.0, 1.0);
    const vec3 origin = near_point.xyz / near_point.w;
    const vec3 direction = normalize(far_point.xyz / far_point.w - origin);
    const vec3 sky = mix(vec3(0.86, 0.88, 0.91), vec3(0.62, 0.69, 0.78),
                         clamp(direction.y * 1.5 + 0.3, 0.0, 1.0));
    vec3 color = sky;
    if (direction.y < -1e-4) {
        const vec3 ground = origin + direction * ((u_ground_height - origin.y) / direction.y);
        const float d = length(ground.xz - u_ground_center.xz) / u_ground_radius;
        color = mix(vec3(0.78, 0.76, 0.72), sky, smoothstep(0.35, 1.0, d));
    }
    o_color = vec4(color, 1.0);
}
