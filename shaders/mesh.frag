#version 430 core
// Two-light shading (a warm key from the upper left, a cool fill from the right, a rim from
// behind) over a sky/ground hemisphere ambient; or the heat map of the displacement magnitude;
// or one flat colour (shadows, bones drawn on top).
in vec3 v_position_view;
in vec3 v_normal_view;
in float v_heat;

uniform vec3 u_color;
uniform float u_opacity;
uniform int u_shading;  // 0 lit, 1 lit heat map, 2 flat
uniform bool u_face_eye;  // points: no facing, so light the side toward the eye

out vec4 o_color;

// Blue (no displacement) through cyan, green and yellow to red (the largest).
vec3 heat_color(float t) {
    const vec3 stops[5] = vec3[](vec3(0.15, 0.25, 0.85), vec3(0.1, 0.75, 0.9),
                                 vec3(0.3, 0.85, 0.3), vec3(0.98, 0.85, 0.2),
                                 vec3(0.9, 0.15, 0.1));
    const float x = clamp(t, 0.0, 1.0) * 4.0;
    const int i = min(int(x), 3);
    return mix(stops[i], stops[i + 1], x - float(i));
}

void main() {
    if (u_shading == 2) {
        o_color = vec4(u_color, u_opacity);
        return;
    }
    vec3 base = u_color;
    if (u_shading == 1 && v_heat >= 0.0) base = heat_color(v_heat);
    vec3 n = normalize(v_normal_view);
    const vec3 to_eye = normalize(-v_position_view);
    if (u_face_eye ? dot(n, to_eye) < 0.0 : !gl_FrontFacing)
        n = -n;  // open meshes and cut caps show their inside lit too
    const vec3 key = normalize(vec3(-0.55, 0.65, 0.55));
    const vec3 fill = normalize(vec3(0.75, 0.15, 0.45));
    const vec3 rim = normalize(vec3(0.3, 0.5, -0.8));
    const vec3 ambient = mix(vec3(0.20, 0.18, 0.16), vec3(0.30, 0.33, 0.38), 0.5 + 0.5 * n.y);
    const float key_light = max(dot(n, key), 0.0);
    const float specular = pow(max(dot(n, normalize(key + to_eye)), 0.0), 40.0) * 0.25;
    vec3 color = base * (ambient + 0.85 * key_light * vec3(1.0, 0.96, 0.9) +
                         0.35 * max(dot(n, fill), 0.0) * vec3(0.8, 0.9, 1.0)) +
                 specular * vec3(1.0) + 0.25 * pow(max(dot(n, rim), 0.0), 2.0) * vec3(0.9, 0.95, 1.0);
    o_color = vec4(min(color, vec3(1.0)), u_opacity);
}
