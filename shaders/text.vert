#version 430 core
// Text quads from stb_easy_font in pixels from the viewport's top left corner.
layout(location = 0) in vec2 a_pixel;

uniform vec2 u_viewport;
uniform vec2 u_offset;  // pixels, for the outline

void main() {
    const vec2 pixel = a_pixel + u_offset;
    gl_Position = vec4(pixel.x / u_viewport.x * 2.0 - 1.0, 1.0 - pixel.y / u_viewport.y * 2.0, 0.0,
                       1.0);
}
