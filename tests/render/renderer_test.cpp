// render::Renderer and OffscreenTarget on baked mannequiny: pictures have the requested size, show
// the character (pixels that differ from the same frame drawn without it), change with the
// pose, and do not depend on the backend (the CPU runtime's vertices uploaded, or the GPU
// Deformer's output drawn as is), also for primitives drawn as points. Without an OpenGL 4.3
// context every test skips and says why.
#include "sweepskin/render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <glm/geometric.hpp>

#include "gl_context.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/gpu/deformer.h"

namespace sweepskin {
namespace {

constexpr uint32_t kWidth = 160, kHeight = 240;

// Baked mannequiny and its rig, shared by the tests.
struct Baked {
    SweepAsset asset;
    std::shared_ptr<SweepRig> rig;
};

const Baked& mannequiny() {
    static const Baked baked = [] {
        Baked m;
        Scene scene;
        std::string error;
        EXPECT_TRUE(gltf::load(SWEEPSKIN_TEST_DATA "/mannequiny.glb", &scene, &error)) << error;
        baker::BakeReport report;
        EXPECT_TRUE(baker::bake(scene, {}, &m.asset, &report, &error)) << error;
        m.rig = make_sweep_rig(m.asset, &error);
        EXPECT_TRUE(m.rig) << error;
        return m;
    }();
    return baked;
}

class RendererTest : public ::testing::Test {
  protected:
    void SetUp() override {
        SWEEPSKIN_SKIP_WITHOUT_GL();
        asset_ = mannequiny().asset;
        std::string error;
        ASSERT_TRUE(make_character(asset_, mannequiny().rig, Deformer::sweep, &character_, &error))
            << error;
        frame_ = make_sweep_state(asset_);
        ASSERT_TRUE(render::OffscreenTarget::create(kWidth, kHeight, &target_, &error)) << error;
        ASSERT_TRUE(render::Renderer::create(asset_.scene, &renderer_, &error)) << error;
        // Framed on the bind pose's box, as `sweepskin render` frames its frames.
        pose_at(0.0f);
        glm::vec3 lo(1e30f), hi(-1e30f);
        const std::vector<float> v = cpu_vertices();
        for (size_t i = 0; i < v.size(); i += 6) {
            const glm::vec3 p(v[i], v[i + 1], v[i + 2]);
            lo = glm::min(lo, p), hi = glm::max(hi, p);
        }
        const float aspect = float(kWidth) / float(kHeight);
        view_ =
            render::orbit_view(0.5f * (lo + hi), render::framing_distance(lo, hi, 20, 8, aspect),
                               20, 8, aspect, lo.y, glm::length(hi - lo));
    }

    render::Image draw(uint32_t vertex_buffer) {
        target_.bind();
        renderer_.begin_frame(view_, kWidth, kHeight);
        if (vertex_buffer) {
            renderer_.draw_shadow(vertex_buffer);
            renderer_.draw_character(vertex_buffer, {});
        }
        render::Image image;
        target_.read(&image);
        return image;
    }
    // One walk pose.
    void pose_at(float time) {
        pose_clip(character_, 0, time);
        ASSERT_TRUE(update_character(character_, frame_.get()));
    }
    // Every vertex through the CPU backend, 6 floats each (the compute deformer's layout).
    std::vector<float> cpu_vertices() const {
        std::vector<float> out(6 * vertex_count(asset_.scene));
        EXPECT_TRUE(deform_character(character_, frame_.get(),
                                     interleaved_layout(asset_.scene, gpu::kOutputStride,
                                                        gpu::kPositionOffset, gpu::kNormalOffset),
                                     out.data(), out.size() * sizeof(float)));
        return out;
    }
    render::Image draw_cpu(float time) {
        pose_at(time);
        return draw(renderer_.upload_vertices(cpu_vertices()));
    }

    SweepAsset asset_;
    Character character_;
    SweepStatePtr frame_;
    render::OffscreenTarget target_;
    render::Renderer renderer_;
    render::View view_;
};

// Pixels whose colour differs by more than `threshold` in some channel.
size_t differing_pixels(const render::Image& a, const render::Image& b, int threshold) {
    size_t count = 0;
    for (size_t i = 0; i + 3 < a.rgba.size(); i += 4)
        for (size_t c = 0; c < 3; ++c)
            if (std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])) > threshold) {
                ++count;
                break;
            }
    return count;
}

TEST_F(RendererTest, PictureHasTheSizeAndShowsTheCharacter) {
    const render::Image backdrop = draw(0);
    const render::Image frame = draw_cpu(0.3f);
    ASSERT_EQ(frame.width, kWidth);
    ASSERT_EQ(frame.height, kHeight);
    ASSERT_EQ(frame.rgba.size(), size_t(4) * kWidth * kHeight);
    // A framed standing character covers a good part of the picture, but not all of it.
    const size_t character = differing_pixels(frame, backdrop, 8);
    std::printf("character (and shadow) pixels: %zu of %u\n", character, kWidth * kHeight);
    EXPECT_GT(character, size_t(kWidth * kHeight) / 10);
    EXPECT_LT(character, size_t(kWidth * kHeight) * 3 / 4);
    // Opaque everywhere: the sky and the ground cover what the character does not.
    for (size_t i = 3; i < frame.rgba.size(); i += 4) ASSERT_EQ(frame.rgba[i], 255);
}

TEST_F(RendererTest, PosesGiveDifferentPictures) {
    const render::Image a = draw_cpu(0.1f), b = draw_cpu(0.6f);
    EXPECT_GT(differing_pixels(a, b, 8), size_t(kWidth * kHeight) / 50);
}

TEST_F(RendererTest, CpuAndGpuBackendsDrawTheSamePicture) {
    gpu::ComputeDeformer deformer;
    std::string error;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset_, *character_.rig, &deformer, &error)) << error;
    for (const float time : {0.1f, 0.45f, 0.8f}) {
        const render::Image cpu = draw_cpu(time);
        ASSERT_TRUE(deformer.update(character_, frame_.get()));
        const render::Image gpu = draw(deformer.output_buffer());
        // Positions agree to about 1e-7 of the height, so at most a few edge pixels may round
        // the other way.
        const size_t differing = differing_pixels(cpu, gpu, 2);
        std::printf("t = %.2f: %zu of %u pixels differ by more than 2/255\n", double(time),
                    differing, kWidth * kHeight);
        EXPECT_LE(differing, size_t(kWidth * kHeight) / 1000) << "t = " << time;
    }
}

TEST_F(RendererTest, PrimitivesWithoutTrianglesAreDrawnAsPoints) {
    // mannequiny's vertices without its triangles: a point cloud sampled on its surface, as a
    // point-cloud bake's torso is. Without the dots the picture would be the backdrop alone.
    for (Mesh& mesh : asset_.scene.meshes)
        for (Primitive& primitive : mesh.primitives) primitive.indices.clear();
    std::string error;
    ASSERT_TRUE(render::Renderer::create(asset_.scene, &renderer_, &error)) << error;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset_, *character_.rig, &deformer, &error)) << error;
    const render::Image backdrop = draw(0), cpu = draw_cpu(0.3f);
    const size_t shown = differing_pixels(cpu, backdrop, 8);
    std::printf("points (and their shadow) cover %zu of %u pixels\n", shown, kWidth * kHeight);
    EXPECT_GT(shown, size_t(kWidth * kHeight) / 20);
    ASSERT_TRUE(deformer.update(character_, frame_.get()));
    const size_t differing = differing_pixels(cpu, draw(deformer.output_buffer()), 2);
    std::printf("CPU and GPU points: %zu pixels differ by more than 2/255\n", differing);
    EXPECT_LE(differing, size_t(kWidth * kHeight) / 1000);
}

TEST(Image, TilesArePastedClippedAndEncoded) {
    render::Image tile{2, 2, std::vector<uint8_t>(16, 200)},
        sheet{3, 3, std::vector<uint8_t>(36, 0)};
    render::paste(tile, 2, 1, sheet);  // one column fits
    for (uint32_t y = 0; y < 3; ++y)
        for (uint32_t x = 0; x < 3; ++x)
            EXPECT_EQ(sheet.rgba[4 * (y * 3 + x)], x == 2 && y >= 1 ? 200 : 0) << x << "," << y;
    EXPECT_EQ(render::encode_png(sheet).substr(1, 3), "PNG");
}

TEST(Camera, FramingDistanceFitsTheBoxTightly) {
    const glm::vec3 lo(-0.4f, 0.0f, -0.2f), hi(0.5f, 1.8f, 0.3f);
    for (const float yaw : {0.0f, 35.0f, 90.0f, -120.0f})
        for (const float pitch : {-20.0f, 0.0f, 8.0f, 60.0f})
            for (const float aspect : {0.5f, 1.0f, 2.0f}) {
                const glm::vec3 center = 0.5f * (lo + hi);
                const render::View v =
                    render::orbit_view(center, render::framing_distance(lo, hi, yaw, pitch, aspect),
                                       yaw, pitch, aspect, lo.y, 1.0f);
                float widest = 0.0f;
                for (int corner = 0; corner < 8; ++corner) {
                    const glm::vec4 clip =
                        v.projection * v.view *
                        glm::vec4(corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y,
                                  corner & 4 ? hi.z : lo.z, 1.0f);
                    ASSERT_GT(clip.w, 0.0f);
                    widest =
                        std::max({widest, std::fabs(clip.x / clip.w), std::fabs(clip.y / clip.w)});
                }
                // Every corner in view, the outermost within the margin of the edge.
                EXPECT_LE(widest, 1.0f) << yaw << " " << pitch << " " << aspect;
                EXPECT_GT(widest, 0.9f) << yaw << " " << pitch << " " << aspect;
            }
}

TEST(Camera, UpRotationTurnsTheUpAxisOntoY) {
    for (const glm::vec3 up : {glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, -1),
                               glm::vec3(1, 0, 0), glm::vec3(0, -1, 0)}) {
        const glm::mat4 r = render::up_rotation(up);
        EXPECT_LT(glm::length(glm::vec3(r * glm::vec4(up, 0.0f)) - glm::vec3(0, 1, 0)), 1e-6f)
            << up.x << " " << up.y << " " << up.z;
    }
    // A z-up scan facing -y (Blender's front) faces +z, glTF's front, after it.
    const glm::vec3 front(render::up_rotation(glm::vec3(0, 0, 1)) * glm::vec4(0, -1, 0, 0));
    EXPECT_LT(glm::length(front - glm::vec3(0, 0, 1)), 1e-6f);
}

TEST(OffscreenTarget, RefusesSizesOutOfRange) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    render::OffscreenTarget target;
    std::string error;
    EXPECT_FALSE(render::OffscreenTarget::create(0, 10, &target, &error));
    EXPECT_NE(error.find("0x10"), std::string::npos) << error;
}

}  // namespace
}  // namespace sweepskin
