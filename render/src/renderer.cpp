// The renderer's GL side: shaders/mesh.*, backdrop.* and text.* (embedded at build
// time), a vertex array whose attribute formats match gpu::Deformer's output, and a
// multisampled offscreen framebuffer for headless pictures.
#include "sweepskin/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "program.h"  // sweepskin::gpu's, through sweepskin_gpu_internal
#include "shaders.h"
#include "sweepskin/asset.h"
#include "sweepskin/gpu/deformer.h"
#include "sweepskin/lattice.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#include <stb/stb_easy_font.h>
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace sweepskin::render {
namespace {

constexpr int kLit = 0, kHeat = 1, kFlat = 2;
constexpr float kFieldOfViewDegrees = 30.0f;  // vertical
// Toward the light that casts the ground shadow: high, a little left and in front.
const glm::vec3 kShadowLight = glm::normalize(glm::vec3(-0.35f, 1.0f, 0.3f));
constexpr size_t kTextBytes = 64 * 1024;  // stb_easy_font quads: about 270 bytes per glyph
// Point primitives' dots: wide enough that a sampled surface reads as closed at the density of
// a 10^5-point body, and as wide relative to the picture at any size.
constexpr float kPointPixelsPerHeight = 1.0f / 200.0f, kMinPointPixels = 2.0f;

bool fail(std::string* error, const std::string& sentence) {
    if (error) *error = sentence;
    return false;
}

GLint uniform(GLuint program, const char* name) {
    return glGetUniformLocation(program, name);
}

// Grows `buffer` to hold `bytes` when it cannot (the old contents are dropped).
void reserve(GLuint buffer, GLenum target, size_t bytes, size_t* capacity) {
    if (bytes <= *capacity) return;
    *capacity = std::max(bytes, 2 * *capacity);
    glBindBuffer(target, buffer);
    glBufferData(target, GLsizeiptr(*capacity), nullptr, GL_DYNAMIC_DRAW);
}

// Blends colour by the source's opacity but leaves the picture's alpha as it is (opaque), so
// translucent draws do not make the saved image translucent.
void blend_keeping_opacity() {
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
}

// Projects points onto the ground plane along kShadowLight.
glm::mat4 flatten_onto_ground(float height) {
    const float kx = kShadowLight.x / kShadowLight.y, kz = kShadowLight.z / kShadowLight.y;
    glm::mat4 m(1.0f);
    m[1] = glm::vec4(-kx, 0.0f, -kz, 0.0f);
    m[3] = glm::vec4(kx * height, height, kz * height, 1.0f);
    return m;
}

// The camera's unit direction from its target.
glm::vec3 eye_direction(float yaw_degrees, float pitch_degrees) {
    const float yaw = glm::radians(yaw_degrees), pitch = glm::radians(pitch_degrees);
    return glm::vec3(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                     std::cos(yaw) * std::cos(pitch));
}

}  // namespace

View orbit_view(const glm::vec3& target, float distance, float yaw_degrees, float pitch_degrees,
                float aspect, float ground_height, float ground_radius) {
    View v;
    v.view = glm::lookAt(target + distance * eye_direction(yaw_degrees, pitch_degrees), target,
                         glm::vec3(0, 1, 0));
    v.projection = glm::perspective(glm::radians(kFieldOfViewDegrees), aspect, distance * 0.02f,
                                    4.0f * (distance + ground_radius));
    v.ground_height = ground_height;
    v.ground_center = glm::vec3(target.x, ground_height, target.z);
    v.ground_radius = ground_radius;
    return v;
}

glm::mat4 up_rotation(const glm::vec3& up) {
    const glm::vec3 y(0, 1, 0);
    const glm::vec3 axis = glm::cross(up, y);
    const float sine = glm::length(axis), cosine = glm::dot(up, y);
    if (sine < 1e-6f)  // along y already, or upside down: turn over about x
        return cosine > 0.0f ? glm::mat4(1.0f)
                             : glm::rotate(glm::mat4(1.0f), glm::pi<float>(), glm::vec3(1, 0, 0));
    return glm::rotate(glm::mat4(1.0f), std::atan2(sine, cosine), axis / sine);
}

float framing_distance(const glm::vec3& lo, const glm::vec3& hi, float yaw_degrees,
                       float pitch_degrees, float aspect) {
    constexpr float kMargin = 1.06f;
    const glm::vec3 back = eye_direction(yaw_degrees, pitch_degrees);
    const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), back));
    const glm::vec3 up = glm::cross(back, right);
    const float tan_y = std::tan(glm::radians(kFieldOfViewDegrees) / 2.0f), tan_x = tan_y * aspect;
    const glm::vec3 center = 0.5f * (lo + hi);
    // A corner at (x, y) across and z toward the camera is in view from distance d when
    // |x| <= (d - z) tan_x and |y| <= (d - z) tan_y.
    float distance = 0.0f;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 p = glm::vec3(corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y,
                                      corner & 4 ? hi.z : lo.z) -
                            center;
        const float z = glm::dot(p, back);
        distance = std::max({distance, z + kMargin * std::fabs(glm::dot(p, right)) / tan_x,
                             z + kMargin * std::fabs(glm::dot(p, up)) / tan_y});
    }
    return std::max(distance, 1e-6f);
}

std::vector<float> displacement_heat(const SweepAsset& asset) {
    std::vector<float> heat(vertex_count(asset.scene), -1.0f);
    float largest = 0.0f;
    for (const Limb& limb : asset.limbs)
        for (const LimbVertex& v : limb.vertices) {
            const float d =
                std::fabs(evaluate(limb.layers[v.layer].lattice, v.u, v.v) + v.residual);
            heat[v.vertex] = d;
            largest = std::max(largest, d);
        }
    if (largest > 0.0f)
        for (float& h : heat)
            if (h >= 0.0f) h /= largest;
    return heat;
}

std::string encode_png(const Image& image) {
    std::string png;
    stbi_write_png_to_func(
        [](void* context, void* data, int size) {
            static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                       size_t(size));
        },
        &png, int(image.width), int(image.height), 4, image.rgba.data(), int(4 * image.width));
    return png;
}

void read_framebuffer(uint32_t width, uint32_t height, Image* out) {
    out->width = width, out->height = height;
    out->rgba.resize(size_t(4) * width * height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, GLsizei(width), GLsizei(height), GL_RGBA, GL_UNSIGNED_BYTE,
                 out->rgba.data());
    // GL's rows run bottom up; images top down.
    const size_t row = size_t(4) * width;
    std::vector<uint8_t> swap(row);
    for (uint32_t y = 0; y < height / 2; ++y) {
        uint8_t* a = &out->rgba[y * row];
        uint8_t* b = &out->rgba[(height - 1 - y) * row];
        std::memcpy(swap.data(), a, row), std::memcpy(a, b, row), std::memcpy(b, swap.data(), row);
    }
}

void paste(const Image& tile, uint32_t x, uint32_t y, Image& into) {
    if (x >= into.width || y >= into.height) return;
    const uint32_t w = std::min(tile.width, into.width - x),
                   h = std::min(tile.height, into.height - y);
    for (uint32_t r = 0; r < h; ++r)
        std::memcpy(&into.rgba[(size_t(y + r) * into.width + x) * 4],
                    &tile.rgba[size_t(r) * tile.width * 4], size_t(w) * 4);
}

// --- OffscreenTarget ---

OffscreenTarget::OffscreenTarget(OffscreenTarget&& other) noexcept {
    *this = std::move(other);
}

OffscreenTarget& OffscreenTarget::operator=(OffscreenTarget&& other) noexcept {
    if (this != &other) {
        release();
        width_ = std::exchange(other.width_, 0), height_ = std::exchange(other.height_, 0);
        framebuffer_ = std::exchange(other.framebuffer_, 0);
        color_ = std::exchange(other.color_, 0), depth_ = std::exchange(other.depth_, 0);
        resolve_framebuffer_ = std::exchange(other.resolve_framebuffer_, 0);
        resolve_color_ = std::exchange(other.resolve_color_, 0);
    }
    return *this;
}

OffscreenTarget::~OffscreenTarget() {
    release();
}

void OffscreenTarget::release() {
    if (!framebuffer_) return;
    const GLuint framebuffers[] = {framebuffer_, resolve_framebuffer_};
    const GLuint renderbuffers[] = {color_, depth_, resolve_color_};
    glDeleteFramebuffers(2, framebuffers);
    glDeleteRenderbuffers(3, renderbuffers);
    framebuffer_ = color_ = depth_ = resolve_framebuffer_ = resolve_color_ = 0;
}

bool OffscreenTarget::create(uint32_t width, uint32_t height, OffscreenTarget* out,
                             std::string* error) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        return fail(error, "The picture size " + std::to_string(width) + "x" +
                               std::to_string(height) + " is outside 1x1 to 16384x16384.");
    if (epoxy_gl_version() < 43)
        return fail(error, "No OpenGL 4.3 context is current to draw into.");
    OffscreenTarget t;
    t.width_ = width, t.height_ = height;
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const GLsizei samples = std::min<GLsizei>(8, max_samples);
    GLuint framebuffers[2], renderbuffers[3];
    glGenFramebuffers(2, framebuffers);
    glGenRenderbuffers(3, renderbuffers);
    t.framebuffer_ = framebuffers[0], t.resolve_framebuffer_ = framebuffers[1];
    t.color_ = renderbuffers[0], t.depth_ = renderbuffers[1], t.resolve_color_ = renderbuffers[2];
    const auto attach = [&](GLuint framebuffer, GLuint renderbuffer, GLenum attachment,
                            GLenum format, GLsizei sample_count) {
        glBindRenderbuffer(GL_RENDERBUFFER, renderbuffer);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, sample_count, format, GLsizei(width),
                                         GLsizei(height));
        glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, renderbuffer);
    };
    attach(t.framebuffer_, t.color_, GL_COLOR_ATTACHMENT0, GL_RGBA8, samples);
    attach(t.framebuffer_, t.depth_, GL_DEPTH_STENCIL_ATTACHMENT, GL_DEPTH24_STENCIL8, samples);
    const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    attach(t.resolve_framebuffer_, t.resolve_color_, GL_COLOR_ATTACHMENT0, GL_RGBA8, 0);
    if (!complete || glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return fail(error, "The driver cannot make a " + std::to_string(width) + "x" +
                               std::to_string(height) + " offscreen framebuffer.");
    *out = std::move(t);
    out->bind();
    return true;
}

void OffscreenTarget::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, GLsizei(width_), GLsizei(height_));
}

void OffscreenTarget::read(Image* out) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_framebuffer_);
    glBlitFramebuffer(0, 0, GLint(width_), GLint(height_), 0, 0, GLint(width_), GLint(height_),
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_framebuffer_);
    read_framebuffer(width_, height_, out);
    bind();
}

// --- Renderer ---

Renderer::Renderer(Renderer&& other) noexcept {
    *this = std::move(other);
}

Renderer& Renderer::operator=(Renderer&& other) noexcept {
    if (this != &other) {
        release();
        mesh_program_ = std::exchange(other.mesh_program_, 0);
        backdrop_program_ = std::exchange(other.backdrop_program_, 0);
        text_program_ = std::exchange(other.text_program_, 0);
        vertex_array_ = std::exchange(other.vertex_array_, 0);
        text_vertex_array_ = std::exchange(other.text_vertex_array_, 0);
        empty_vertex_array_ = std::exchange(other.empty_vertex_array_, 0);
        character_indices_ = std::exchange(other.character_indices_, 0);
        character_vertices_ = std::exchange(other.character_vertices_, 0);
        heat_ = std::exchange(other.heat_, 0);
        overlay_vertices_ = std::exchange(other.overlay_vertices_, 0);
        overlay_indices_ = std::exchange(other.overlay_indices_, 0);
        text_vertices_ = std::exchange(other.text_vertices_, 0);
        character_index_count_ = other.character_index_count_;
        point_firsts_ = std::move(other.point_firsts_);
        point_counts_ = std::move(other.point_counts_);
        vertex_count_ = other.vertex_count_;
        overlay_vertex_capacity_ = std::exchange(other.overlay_vertex_capacity_, 0);
        overlay_index_capacity_ = std::exchange(other.overlay_index_capacity_, 0);
        overlay_staging_ = std::move(other.overlay_staging_);
        text_staging_ = std::move(other.text_staging_);
        text_triangles_ = std::move(other.text_triangles_);
        view_ = other.view_;
        viewport_width_ = other.viewport_width_, viewport_height_ = other.viewport_height_;
    }
    return *this;
}

Renderer::~Renderer() {
    release();
}

void Renderer::release() {
    if (!mesh_program_ && !vertex_array_) return;
    glDeleteProgram(mesh_program_), glDeleteProgram(backdrop_program_),
        glDeleteProgram(text_program_);
    const GLuint arrays[] = {vertex_array_, text_vertex_array_, empty_vertex_array_};
    glDeleteVertexArrays(3, arrays);
    const GLuint buffers[] = {character_indices_, character_vertices_, heat_,
                              overlay_vertices_,  overlay_indices_,    text_vertices_};
    glDeleteBuffers(6, buffers);
    mesh_program_ = backdrop_program_ = text_program_ = 0;
    vertex_array_ = text_vertex_array_ = empty_vertex_array_ = 0;
}

bool Renderer::create(const Scene& scene, Renderer* out, std::string* error) {
    if (epoxy_gl_version() < 43)
        return fail(error, "No OpenGL 4.3 context is current to draw with.");
    Renderer r;
    r.mesh_program_ =
        gpu::compile_draw("mesh", shaders::kMeshVertex, shaders::kMeshFragment, error);
    if (r.mesh_program_)
        r.backdrop_program_ = gpu::compile_draw("backdrop", shaders::kBackdropVertex,
                                                shaders::kBackdropFragment, error);
    if (r.backdrop_program_)
        r.text_program_ =
            gpu::compile_draw("text", shaders::kTextVertex, shaders::kTextFragment, error);
    if (!r.text_program_) return false;

    // Every primitive's triangles, offset to its first vertex in the Deformer's order; the
    // vertices of those without any are points.
    std::vector<uint32_t> indices;
    uint32_t first = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives) {
            for (uint32_t index : prim.indices) indices.push_back(first + index);
            if (prim.indices.empty() && !prim.positions.empty()) {
                r.point_firsts_.push_back(int32_t(first));
                r.point_counts_.push_back(int32_t(prim.positions.size()));
            }
            first += uint32_t(prim.positions.size());
        }
    r.vertex_count_ = first;
    r.character_index_count_ = indices.size();

    GLuint buffers[6];
    glGenBuffers(6, buffers);
    r.character_indices_ = buffers[0], r.character_vertices_ = buffers[1], r.heat_ = buffers[2];
    r.overlay_vertices_ = buffers[3], r.overlay_indices_ = buffers[4],
    r.text_vertices_ = buffers[5];
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.character_indices_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(uint32_t)),
                 indices.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, r.character_vertices_);
    glBufferData(GL_ARRAY_BUFFER,
                 GLsizeiptr(std::max<size_t>(1, r.vertex_count_) * gpu::kOutputStride), nullptr,
                 GL_DYNAMIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, r.heat_);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(std::max<size_t>(1, r.vertex_count_) * sizeof(float)),
                 nullptr, GL_STATIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);

    // Binding 0: position and normal as the Deformer writes them; binding 1: the heat value.
    GLuint arrays[3];
    glGenVertexArrays(3, arrays);
    r.vertex_array_ = arrays[0], r.text_vertex_array_ = arrays[1],
    r.empty_vertex_array_ = arrays[2];
    glBindVertexArray(r.vertex_array_);
    glVertexAttribFormat(0, 3, GL_FLOAT, GL_FALSE, GLuint(gpu::kPositionOffset));
    glVertexAttribFormat(1, 3, GL_FLOAT, GL_FALSE, GLuint(gpu::kNormalOffset));
    glVertexAttribFormat(2, 1, GL_FLOAT, GL_FALSE, 0);
    glVertexAttribBinding(0, 0), glVertexAttribBinding(1, 0), glVertexAttribBinding(2, 1);
    glEnableVertexAttribArray(0), glEnableVertexAttribArray(1);
    glBindVertexArray(r.text_vertex_array_);
    glVertexAttribFormat(0, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexAttribBinding(0, 0);
    glEnableVertexAttribArray(0);
    glBindVertexArray(0);

    r.text_staging_.resize(kTextBytes);
    r.text_triangles_.reserve(kTextBytes / 16 / 4 * 6 * 2);
    glBindBuffer(GL_ARRAY_BUFFER, r.text_vertices_);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(r.text_triangles_.capacity() * sizeof(float)), nullptr,
                 GL_DYNAMIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (glGetError() != GL_NO_ERROR)
        return fail(error, "The driver refused the renderer's buffers (out of GPU memory?).");
    *out = std::move(r);
    return true;
}

uint32_t Renderer::upload_vertices(Span<const float> vertices) {
    if (vertices.size != 6 * vertex_count_) return 0;
    glBindBuffer(GL_ARRAY_BUFFER, character_vertices_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(vertices.size * sizeof(float)), vertices.data);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    return character_vertices_;
}

void Renderer::set_heat(Span<const float> values) {
    if (values.size != vertex_count_) return;
    glBindBuffer(GL_ARRAY_BUFFER, heat_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(values.size * sizeof(float)), values.data);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void Renderer::begin_frame(const View& view, uint32_t width, uint32_t height) {
    view_ = view;
    viewport_width_ = std::max(1u, width), viewport_height_ = std::max(1u, height);
    glViewport(0, 0, GLsizei(viewport_width_), GLsizei(viewport_height_));
    glDepthMask(GL_TRUE);
    glStencilMask(0xff);
    glClearDepth(1.0);
    glClearStencil(0);
    glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    glDisable(GL_DEPTH_TEST), glDisable(GL_BLEND), glDisable(GL_STENCIL_TEST),
        glDisable(GL_CULL_FACE);
    glUseProgram(backdrop_program_);
    glUniformMatrix4fv(uniform(backdrop_program_, "u_inverse_view_projection"), 1, GL_FALSE,
                       glm::value_ptr(glm::inverse(view.projection * view.view)));
    glUniform1f(uniform(backdrop_program_, "u_ground_height"), view.ground_height);
    glUniform3fv(uniform(backdrop_program_, "u_ground_center"), 1,
                 glm::value_ptr(view.ground_center));
    glUniform1f(uniform(backdrop_program_, "u_ground_radius"), view.ground_radius);
    glBindVertexArray(empty_vertex_array_);  // the triangle's corners come from gl_VertexID
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glUseProgram(0);
}

void Renderer::bind_program(uint32_t program, const Material& material, int shading) const {
    glUseProgram(program);
    glUniformMatrix4fv(uniform(program, "u_view"), 1, GL_FALSE, glm::value_ptr(view_.view));
    glUniformMatrix4fv(uniform(program, "u_projection"), 1, GL_FALSE,
                       glm::value_ptr(view_.projection));
    glUniformMatrix4fv(uniform(program, "u_model"), 1, GL_FALSE, glm::value_ptr(view_.model));
    glUniformMatrix4fv(uniform(program, "u_flatten"), 1, GL_FALSE, glm::value_ptr(glm::mat4(1.0f)));
    glUniform3fv(uniform(program, "u_color"), 1, glm::value_ptr(material.color));
    glUniform1f(uniform(program, "u_opacity"), material.opacity);
    glUniform1i(uniform(program, "u_shading"), shading);
}

void Renderer::draw_points() const {
    if (point_counts_.empty()) return;
    glPointSize(
        std::max(kMinPointPixels, std::round(float(viewport_height_) * kPointPixelsPerHeight)));
    // A dot has no front or back: its normal is turned toward the eye in the fragment shader.
    const GLint facing = uniform(mesh_program_, "u_face_eye");
    glUniform1i(facing, 1);
    glMultiDrawArrays(GL_POINTS, point_firsts_.data(), point_counts_.data(),
                      GLsizei(point_counts_.size()));
    glUniform1i(facing, 0);
}

void Renderer::draw_triangles(uint32_t vertex_buffer, uint32_t index_buffer, size_t index_count,
                              const Material& material, bool use_heat, bool points) {
    if (!vertex_buffer || (!index_count && !(points && !point_counts_.empty()))) return;
    glBindVertexArray(vertex_array_);
    glBindVertexBuffer(0, vertex_buffer, 0, GLsizei(gpu::kOutputStride));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
    if (use_heat) {
        glBindVertexBuffer(1, heat_, 0, sizeof(float));
        glEnableVertexAttribArray(2);
    } else {
        glDisableVertexAttribArray(2);
        glVertexAttrib1f(2, -1.0f);
    }
    const auto draw = [&] {
        if (index_count)
            glDrawElements(GL_TRIANGLES, GLsizei(index_count), GL_UNSIGNED_INT, nullptr);
        if (points) draw_points();
    };
    if (material.opacity >= 1.0f) {
        draw();
    } else {
        // Depth first, then colour where the depth matches: only the front surface is blended,
        // so a translucent character does not show its own far side.
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        draw();
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glDepthFunc(GL_LEQUAL);
        blend_keeping_opacity();
        draw();
        glDisable(GL_BLEND);
        glDepthFunc(GL_LESS);
    }
    glBindVertexArray(0);
    glUseProgram(0);
}

void Renderer::draw_shadow(uint32_t vertex_buffer) {
    // Flat and translucent on the ground; the stencil keeps overlapping triangles from darkening
    // it twice.
    bind_program(mesh_program_, Material{glm::vec3(0.18f, 0.16f, 0.15f), 0.45f, false}, kFlat);
    glUniformMatrix4fv(uniform(mesh_program_, "u_flatten"), 1, GL_FALSE,
                       glm::value_ptr(flatten_onto_ground(view_.ground_height)));
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 0, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_INCR);
    blend_keeping_opacity();
    glBindVertexArray(vertex_array_);
    glBindVertexBuffer(0, vertex_buffer, 0, GLsizei(gpu::kOutputStride));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, character_indices_);
    glDisableVertexAttribArray(2);
    if (character_index_count_)
        glDrawElements(GL_TRIANGLES, GLsizei(character_index_count_), GL_UNSIGNED_INT, nullptr);
    draw_points();
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_BLEND);
    glDisable(GL_STENCIL_TEST);
}

void Renderer::draw_character(uint32_t vertex_buffer, const Material& material) {
    bind_program(mesh_program_, material, material.heat ? kHeat : kLit);
    glEnable(GL_DEPTH_TEST);
    draw_triangles(vertex_buffer, character_indices_, character_index_count_, material,
                   material.heat, true);
}

void Renderer::draw_mesh(const TriangleMesh& mesh, const Material& material, bool on_top) {
    if (mesh.indices.empty()) return;
    overlay_staging_.resize(6 * mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        std::memcpy(&overlay_staging_[6 * i], &mesh.positions[i], sizeof(glm::vec3));
        std::memcpy(&overlay_staging_[6 * i + 3], &mesh.normals[i], sizeof(glm::vec3));
    }
    const size_t vertex_bytes = overlay_staging_.size() * sizeof(float);
    const size_t index_bytes = mesh.indices.size() * sizeof(uint32_t);
    reserve(overlay_vertices_, GL_ARRAY_BUFFER, vertex_bytes, &overlay_vertex_capacity_);
    reserve(overlay_indices_, GL_ARRAY_BUFFER, index_bytes, &overlay_index_capacity_);
    glBindBuffer(GL_ARRAY_BUFFER, overlay_vertices_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(vertex_bytes), overlay_staging_.data());
    glBindBuffer(GL_ARRAY_BUFFER, overlay_indices_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(index_bytes), mesh.indices.data());
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    bind_program(mesh_program_, material, kLit);
    on_top ? glDisable(GL_DEPTH_TEST) : glEnable(GL_DEPTH_TEST);
    draw_triangles(overlay_vertices_, overlay_indices_, mesh.indices.size(), material, false,
                   false);
}

void Renderer::draw_text(float x, float y, const char* text, float scale, const glm::vec3& color) {
    // stb_easy_font writes 4 vertices (x, y, z, rgba8: 16 bytes) per quad; draw them as
    // triangles, scaled about the text's corner.
    const int quads = stb_easy_font_print(0.0f, 0.0f, const_cast<char*>(text), nullptr,
                                          text_staging_.data(), int(text_staging_.size()));
    text_triangles_.clear();
    for (int q = 0; q < quads; ++q) {
        float corner[4][2];
        for (int k = 0; k < 4; ++k) {
            float p[2];
            std::memcpy(p, &text_staging_[size_t(16 * (4 * q + k))], sizeof p);
            corner[k][0] = x + scale * p[0], corner[k][1] = y + scale * p[1];
        }
        for (int k : {0, 1, 2, 0, 2, 3})
            text_triangles_.insert(text_triangles_.end(), {corner[k][0], corner[k][1]});
    }
    if (text_triangles_.empty()) return;
    glBindBuffer(GL_ARRAY_BUFFER, text_vertices_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(text_triangles_.size() * sizeof(float)),
                    text_triangles_.data());
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glUseProgram(text_program_);
    glUniform2f(uniform(text_program_, "u_viewport"), float(viewport_width_),
                float(viewport_height_));
    glDisable(GL_DEPTH_TEST);
    blend_keeping_opacity();
    glBindVertexArray(text_vertex_array_);
    glBindVertexBuffer(0, text_vertices_, 0, 2 * sizeof(float));
    const GLsizei count = GLsizei(text_triangles_.size() / 2);
    // The outline: the glyphs in dark, shifted a pixel each way, under the coloured ones.
    const GLint offset = uniform(text_program_, "u_offset");
    glUniform4f(uniform(text_program_, "u_color"), 0.05f, 0.05f, 0.08f, 0.8f);
    constexpr float kOutline[4][2] = {{1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
    for (const auto& d : kOutline) {
        glUniform2f(offset, d[0], d[1]);
        glDrawArrays(GL_TRIANGLES, 0, count);
    }
    glUniform2f(offset, 0.0f, 0.0f);
    glUniform4f(uniform(text_program_, "u_color"), color.x, color.y, color.z, 1.0f);
    glDrawArrays(GL_TRIANGLES, 0, count);
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glUseProgram(0);
}

}  // namespace sweepskin::render
