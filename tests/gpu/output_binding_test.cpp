// ComputeDeformer::bind_output: characters deformed into one caller-owned GL buffer, as an engine's
// interleaved vertex buffer, at per-character byte offsets and a 32-byte stride whose last 8 bytes
// (the engine's uv) the deformer must not touch; the GL bindings and program the caller had
// survive every call; bad buffers, offsets and strides are refused with one sentence.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>

#include "gl_context.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/gpu/deformer.h"

namespace sweepskin {
namespace {

constexpr size_t kStride = 32;               // position, normal, uv
constexpr float kPositionTolerance = 1e-5f;  // of the character's height
constexpr float kNormalTolerance = 1e-4f;

// Bytes that no deformer writes, to tell untouched bytes from written ones.
std::vector<uint8_t> pattern(size_t bytes) {
    std::vector<uint8_t> out(bytes);
    for (size_t i = 0; i < bytes; ++i) out[i] = uint8_t(i * 7 + 3);
    return out;
}

// The interleaved layout of the character's vertices from byte `offset` of a shared buffer.
std::vector<OutputPrimitive> layout_at(const Scene& scene, size_t offset) {
    std::vector<OutputPrimitive> layout = interleaved_layout(scene, kStride, 0, 12);
    for (OutputPrimitive& p : layout) p.offset += offset;
    return layout;
}

class GpuOutputBinding : public ::testing::Test {
  protected:
    void SetUp() override {
        SWEEPSKIN_SKIP_WITHOUT_GL();
        Scene scene;
        std::string error;
        ASSERT_TRUE(
            gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/mannequiny.glb", &scene, &error))
            << error;
        baker::BakeReport report;
        ASSERT_TRUE(baker::bake(scene, {}, &asset_, &report, &error)) << error;
        rig_ = make_sweep_rig(asset_, &error);
        ASSERT_TRUE(rig_) << error;
        frame_ = make_sweep_state(asset_);
        vertices_ = vertex_count(asset_.scene);
        // Two characters, one swept and one skinned, at different times of the walk.
        const Deformer deformers[2] = {Deformer::sweep, Deformer::lbs};
        for (int c = 0; c < 2; ++c) {
            ASSERT_TRUE(make_character(asset_, rig_, deformers[c], &characters_[c], &error))
                << error;
            pose_clip(characters_[c], 0, 0.2f + 0.35f * float(c));
            ASSERT_TRUE(gpu::ComputeDeformer::create(asset_, *rig_, &deformers_[c], &error))
                << error;
        }
    }

    // Poses character c, deforms it on the GPU, and on the CPU into `expected` at `offset`.
    void deform(int c, size_t offset, std::vector<uint8_t>& expected) {
        ASSERT_TRUE(update_character(characters_[c], frame_.get()));
        ASSERT_TRUE(deformers_[c].update(characters_[c], frame_.get()));
        const std::vector<OutputPrimitive> layout = layout_at(asset_.scene, offset);
        ASSERT_TRUE(deform_character(characters_[c], frame_.get(), layout, expected.data(),
                                     expected.size()));
    }

    // Both buffers' floats agree where the records [offset, offset + n * 32) hold positions and
    // normals, and every other byte is the same.
    void expect_same(const std::vector<uint8_t>& gpu, const std::vector<uint8_t>& cpu,
                     const std::vector<size_t>& offsets) {
        ASSERT_EQ(gpu.size(), cpu.size());
        std::vector<bool> written(gpu.size(), false);
        float position = 0, normal = 0;
        for (size_t offset : offsets)
            for (size_t v = 0; v < vertices_; ++v) {
                const size_t at = offset + v * kStride;
                glm::vec3 g[2], e[2];
                std::memcpy(g, &gpu[at], sizeof(g));
                std::memcpy(e, &cpu[at], sizeof(e));
                position = std::max(position, glm::distance(g[0], e[0]) / asset_.height);
                normal = std::max(normal, glm::distance(g[1], e[1]));
                std::fill(written.begin() + ptrdiff_t(at), written.begin() + ptrdiff_t(at + 24),
                          true);
            }
        EXPECT_LE(position, kPositionTolerance);
        EXPECT_LE(normal, kNormalTolerance);
        size_t differ = 0;
        for (size_t i = 0; i < gpu.size(); ++i) differ += !written[i] && gpu[i] != cpu[i];
        EXPECT_EQ(differ, 0u) << "bytes the deformers must leave as they are";
    }

    SweepAsset asset_;
    std::shared_ptr<const SweepRig> rig_;
    SweepStatePtr frame_;
    size_t vertices_ = 0;
    Character characters_[2];
    gpu::ComputeDeformer deformers_[2];
};

// Two characters in one buffer: the first at byte 64, the second 20 bytes after the first's last
// record (an offset that is no multiple of any binding alignment), with bytes before, between and
// after them; both equal the CPU's CharacterJob in the same layout, and the uv bytes of every
// record and the gaps stay as they were.
TEST_F(GpuOutputBinding, TwoCharactersShareOneBuffer) {
    const size_t offsets[2] = {64, 64 + vertices_ * kStride + 20};
    const size_t bytes = offsets[1] + vertices_ * kStride + 48;
    std::vector<uint8_t> expected = pattern(bytes);
    GLuint buffer = 0;
    glGenBuffers(1, &buffer);
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), expected.data(), GL_DYNAMIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    std::string error;
    for (int c = 0; c < 2; ++c) {
        ASSERT_TRUE(deformers_[c].bind_output(buffer, offsets[c], kStride, &error)) << error;
        deform(c, offsets[c], expected);
    }
    expect_same(testing::read_buffer(buffer, bytes), expected, {offsets[0], offsets[1]});

    // read_back reads where the output went, and buffer 0 returns to the deformer's own, which
    // the next frame fills while the shared buffer keeps what it holds.
    std::vector<glm::vec3> positions, normals;
    ASSERT_TRUE(deformers_[1].read_back(&positions, &normals));
    glm::vec3 first;
    std::memcpy(&first, &expected[offsets[1]], sizeof(first));
    EXPECT_LE(glm::distance(positions[0], first), kPositionTolerance * asset_.height);
    const std::vector<uint8_t> shared = testing::read_buffer(buffer, bytes);
    ASSERT_TRUE(deformers_[1].bind_output(0, 0, 0, &error)) << error;
    pose_clip(characters_[1], 0, 0.9f);
    std::vector<uint8_t> own = pattern(vertices_ * kStride);
    deform(1, 0, own);
    EXPECT_EQ(testing::read_buffer(buffer, bytes), shared);
    ASSERT_TRUE(deformers_[1].read_back(&positions, &normals));
    std::memcpy(&first, &own[0], sizeof(first));
    EXPECT_LE(glm::distance(positions[0], first), kPositionTolerance * asset_.height);
    glDeleteBuffers(1, &buffer);
}

// What the caller had bound (shader storage bindings as ranges and whole buffers, the generic
// binding, the copy buffers, its program) is what it has after bind_output, update and
// read_back.
TEST_F(GpuOutputBinding, LeavesTheCallersStateAsItWas) {
    GLuint buffers[4] = {};
    glGenBuffers(4, buffers);
    for (GLuint b : buffers) {
        glBindBuffer(GL_COPY_WRITE_BUFFER, b);
        glBufferData(GL_COPY_WRITE_BUFFER, GLsizeiptr(vertices_ * kStride + 256), nullptr,
                     GL_DYNAMIC_DRAW);
    }
    const char* source = "#version 430 core\nlayout(local_size_x = 1) in;\nvoid main() {}\n";
    const GLuint program = glCreateShaderProgramv(GL_COMPUTE_SHADER, 1, &source);
    glUseProgram(program);
    GLint alignment = 1;
    glGetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &alignment);
    glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 2, buffers[0], alignment, 64);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, buffers[1]);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[2]);
    glBindBuffer(GL_COPY_READ_BUFFER, buffers[3]);
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffers[0]);
    ASSERT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    const auto state = [] {
        std::vector<GLint64> s;
        for (GLuint i = 0; i < 10; ++i) {
            GLint64 buffer = 0, start = 0, size = 0;
            glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_BINDING, i, &buffer);
            glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_START, i, &start);
            glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_SIZE, i, &size);
            s.insert(s.end(), {buffer, start, size});
        }
        for (GLenum e : {GL_SHADER_STORAGE_BUFFER_BINDING, GL_COPY_READ_BUFFER_BINDING,
                         GL_COPY_WRITE_BUFFER_BINDING, GL_CURRENT_PROGRAM}) {
            GLint64 value = 0;
            glGetInteger64v(e, &value);
            s.push_back(value);
        }
        return s;
    };
    const std::vector<GLint64> before = state();
    EXPECT_NE(before[3 * 2], 0);  // binding 2 holds the caller's range
    std::string error;
    ASSERT_TRUE(deformers_[0].bind_output(buffers[1], 128, kStride, &error)) << error;
    std::vector<uint8_t> expected = pattern(vertices_ * kStride + 256);
    deform(0, 128, expected);
    std::vector<glm::vec3> positions, normals;
    ASSERT_TRUE(deformers_[0].read_back(&positions, &normals));
    EXPECT_EQ(state(), before);
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    glUseProgram(0);
    glDeleteProgram(program);
    glDeleteBuffers(4, buffers);
}

// A buffer too small, an offset or stride not a multiple of 4, a stride shorter than the record
// and a name that is no buffer are each refused with one sentence naming the buffer, and the
// deformer keeps writing where it did.
TEST_F(GpuOutputBinding, RefusesWhatCannotHoldTheRecords) {
    const size_t bytes = 100 + vertices_ * kStride;
    GLuint buffer = 0;
    glGenBuffers(1, &buffer);
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    glBufferData(GL_COPY_WRITE_BUFFER, GLsizeiptr(bytes), nullptr, GL_DYNAMIC_DRAW);
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    gpu::ComputeDeformer& deformer = deformers_[0];
    std::string error;
    ASSERT_TRUE(deformer.bind_output(buffer, 100, kStride, &error)) << error;
    struct Case {
        GLuint buffer;
        size_t offset, stride;
    };
    for (const Case& c :
         {Case{buffer, 104, kStride}, Case{buffer, 102, kStride}, Case{buffer, 0, 30},
          Case{buffer, 0, 20}, Case{buffer + 100, 0, 32}, Case{buffer, 0, ~size_t(0) / 4 * 4}}) {
        error.clear();
        EXPECT_FALSE(deformer.bind_output(c.buffer, c.offset, c.stride, &error));
        EXPECT_NE(error.find("GL buffer " + std::to_string(c.buffer) + " "), std::string::npos)
            << error;
        EXPECT_EQ(error.find('\n'), std::string::npos);
        EXPECT_EQ(error.back(), '.');
    }
    std::vector<uint8_t> expected = pattern(bytes);
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    glBufferSubData(GL_COPY_WRITE_BUFFER, 0, GLsizeiptr(bytes), expected.data());
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    deform(0, 100, expected);
    expect_same(testing::read_buffer(buffer, bytes), expected, {100});
    glDeleteBuffers(1, &buffer);
}

}  // namespace
}  // namespace sweepskin
