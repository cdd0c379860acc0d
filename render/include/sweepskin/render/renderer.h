// Shaded pictures of a character for tools and viewers (GL 4.3 core): a sky and a fading ground
// plane, the character's shadow on it, the character lit by a key and a fill light, overlays
// (sweep surfaces, key ellipsoids, bones) and text. The character is drawn straight from a
// vertex buffer in gpu::Deformer's output layout (sweepskin/gpu/deformer.h), so the GPU backend
// needs no copy; the CPU backend uploads its vertices in that layout with upload_vertices().
//
// A frame: begin_frame, draw_shadow, opaque draw_mesh / draw_character calls, then translucent
// ones (opacity < 1: only the front surface is blended over what is drawn), bones on top, text.
// Everything draws into the framebuffer bound when begin_frame is called (a window's, or an
// OffscreenTarget's). As for gpu::Deformer, every call needs the creating context current, and the
// GL objects are deleted with the object, so destroy it while the context is current.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"
#include "sweepskin/scene.h"
#include "sweepskin/span.h"
#include "sweepskin/tessellate.h"

namespace sweepskin::render {

// Where the camera is and what it sees; the ground plane is horizontal (the world's y is up).
struct View {
    glm::mat4 view{1.0f}, projection{1.0f};
    // The character's (and overlays') coordinates to the world: identity for glTF's y up, a
    // rotation for a scan kept in its own coordinates (up_rotation).
    glm::mat4 model{1.0f};
    float ground_height = 0.0f;
    glm::vec3 ground_center{0.0f};  // the ground fades out around this point
    float ground_radius = 1.0f;
};

// A perspective camera (30 degrees vertical field of view) `distance` from `target`, seen from
// `yaw_degrees` about the vertical (0: from +z, where glTF characters face) and `pitch_degrees`
// above the horizon, for a viewport of `aspect` (width / height); the ground fades out
// `ground_radius` around the point below the target.
SWEEPSKIN_RENDER_API View orbit_view(const glm::vec3& target, float distance, float yaw_degrees,
                                     float pitch_degrees, float aspect, float ground_height,
                                     float ground_radius);

// The rotation that turns `up` (a unit vector) onto the world's +y by the shortest way: for a
// z-up scan, (x, y, z) -> (x, z, -y), so one facing -y (Blender's front) faces +z as glTF does.
SWEEPSKIN_RENDER_API glm::mat4 up_rotation(const glm::vec3& up);

// The distance from the center of the box (lo, hi) at which orbit_view, aimed at that center
// from yaw and pitch, shows the whole box with a small margin.
SWEEPSKIN_RENDER_API float framing_distance(const glm::vec3& lo, const glm::vec3& hi,
                                            float yaw_degrees, float pitch_degrees, float aspect);

struct Material {
    glm::vec3 color{0.80f, 0.68f, 0.58f};
    float opacity = 1.0f;  // below 1: blended, front surface only
    bool heat = false;     // colour by the heat values of set_heat (character only)
};

// Per vertex of a baked character (asset order, as vertex_count counts): the magnitude of its
// displacement from the base surface (lattice + residual) over the largest one, in [0, 1]; -1
// where the vertex is not on a sweep limb. For Material::heat.
SWEEPSKIN_RENDER_API std::vector<float> displacement_heat(const SweepAsset& asset);

// An RGBA8 image, rows from the top.
struct Image {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;
};

// The image as a PNG file's bytes (stb_image_write).
SWEEPSKIN_RENDER_API std::string encode_png(const Image& image);
// Reads the bound read framebuffer's lower left width x height pixels (a window's, after it has
// drawn; allocates and waits for the GPU).
SWEEPSKIN_RENDER_API void read_framebuffer(uint32_t width, uint32_t height, Image* out);
// Copies `tile` into `into` with its top left corner at (x, y), clipped to `into`.
SWEEPSKIN_RENDER_API void paste(const Image& tile, uint32_t x, uint32_t y, Image& into);

// An offscreen multisampled colour + depth/stencil framebuffer of a fixed size.
class SWEEPSKIN_RENDER_API OffscreenTarget {
  public:
    OffscreenTarget() = default;
    OffscreenTarget(OffscreenTarget&& other) noexcept;
    OffscreenTarget& operator=(OffscreenTarget&& other) noexcept;
    OffscreenTarget(const OffscreenTarget&) = delete;
    OffscreenTarget& operator=(const OffscreenTarget&) = delete;
    ~OffscreenTarget();

    // width, height in 1..16384; up to 8 samples per pixel where the driver has them. On
    // failure returns false with one sentence in `error`.
    static bool create(uint32_t width, uint32_t height, OffscreenTarget* out, std::string* error);
    // Binds the framebuffer and sets the viewport to it.
    void bind() const;
    // Resolves the samples and reads the picture back (allocates; waits for the GPU). Leaves
    // this target bound.
    void read(Image* out) const;
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }

  private:
    void release();
    uint32_t width_ = 0, height_ = 0;
    uint32_t framebuffer_ = 0, color_ = 0, depth_ = 0;  // multisampled
    uint32_t resolve_framebuffer_ = 0, resolve_color_ = 0;
};

class SWEEPSKIN_RENDER_API Renderer {
  public:
    Renderer() = default;
    Renderer(Renderer&& other) noexcept;
    Renderer& operator=(Renderer&& other) noexcept;
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;
    ~Renderer();

    // Compiles the draw programs and uploads the triangles of every primitive of `scene` (the
    // character); a primitive without triangles (a point cloud, as gltf::save writes points) is
    // drawn as dots a few pixels wide, more in larger viewports. On failure (no GL 4.3 context
    // current, a shader the driver rejects) returns false with one sentence in `error`.
    static bool create(const Scene& scene, Renderer* out, std::string* error);

    // Copies the character's vertices, 6 floats each (position, normal: the Deformer layout),
    // into the renderer's own vertex buffer and returns that buffer. `vertices` holds
    // 6 * vertex_count(scene) floats (else nothing is copied and 0 returned). No CPU allocation.
    uint32_t upload_vertices(Span<const float> vertices);
    // Per-vertex values for Material::heat (see displacement_heat); one per vertex.
    void set_heat(Span<const float> values);

    // Clears depth and stencil and draws sky and ground over the whole viewport. Width and height
    // are the viewport's, in pixels.
    void begin_frame(const View& view, uint32_t width, uint32_t height);
    // The character's shadow on the ground (light from above), from a vertex buffer in the
    // Deformer layout: call before the character and the opaque overlays.
    void draw_shadow(uint32_t vertex_buffer);
    void draw_character(uint32_t vertex_buffer, const Material& material);
    // An overlay mesh; `on_top` ignores depth (bones seen through the skin). Allocates only when
    // the mesh is larger than every one drawn before.
    void draw_mesh(const TriangleMesh& mesh, const Material& material, bool on_top = false);
    // One line of text, `scale` times stb_easy_font's 7-pixel glyphs, its top left corner at
    // pixel (x, y) from the viewport's top left, with a dark outline so it reads on any backdrop.
    void draw_text(float x, float y, const char* text, float scale, const glm::vec3& color);

  private:
    void release();
    void bind_program(uint32_t program, const Material& material, int shading) const;
    // The triangles, and with `points` the character's point primitives, from `vertex_buffer`.
    void draw_triangles(uint32_t vertex_buffer, uint32_t index_buffer, size_t index_count,
                        const Material& material, bool use_heat, bool points);
    void draw_points() const;

    uint32_t mesh_program_ = 0, backdrop_program_ = 0, text_program_ = 0;
    uint32_t vertex_array_ = 0, text_vertex_array_ = 0, empty_vertex_array_ = 0;
    uint32_t character_indices_ = 0, character_vertices_ = 0, heat_ = 0;
    uint32_t overlay_vertices_ = 0, overlay_indices_ = 0, text_vertices_ = 0;
    size_t character_index_count_ = 0, vertex_count_ = 0;
    // The primitives without triangles: runs of character vertices (glMultiDrawArrays' firsts
    // and counts).
    std::vector<int32_t> point_firsts_, point_counts_;
    size_t overlay_vertex_capacity_ = 0, overlay_index_capacity_ = 0;
    std::vector<float> overlay_staging_;  // interleaved overlay vertices, kept for reuse
    std::vector<char> text_staging_;      // stb_easy_font's quads
    std::vector<float> text_triangles_;
    View view_;
    uint32_t viewport_width_ = 1, viewport_height_ = 1;
};

}  // namespace sweepskin::render
