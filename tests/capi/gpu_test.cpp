// The C API's GPU deformer in a GL context the test makes (the C API never makes one): every
// deformer gives the CPU's vertices in its own buffer and in the caller's at an offset and a
// stride whose other bytes it leaves; bad bindings and instances are statuses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include <epoxy/gl.h>

#include "gl_context.h"
#include "sweepskin/sweepskin.h"

namespace {

using sweepskin_c::Owned;

constexpr size_t kStride = 32, kOffset = 64;
constexpr uint8_t kEngineByte = 0xA5;

float largest_difference(const uint8_t* gpu, size_t gpu_stride, const std::vector<float>& cpu,
                         size_t count) {
    float largest = 0;
    for (size_t v = 0; v < count; ++v)
        for (size_t k = 0; k < 6; ++k) {
            float g;
            std::memcpy(&g, gpu + v * gpu_stride + 4 * k, 4);
            largest = std::max(largest, std::abs(g - cpu[6 * v + k]));
        }
    return largest;
}

TEST(CApiGpu, EveryDeformerGivesTheCpusVerticesInEitherBuffer) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    sweepskin_asset* raw = nullptr;
    ASSERT_EQ(sweepskin_asset_load_file(SWEEPSKIN_TEST_DATA "/RiggedFigure.v3.sweep", &raw),
              SWEEPSKIN_OK);
    const Owned<sweepskin_asset> asset(raw);
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    ASSERT_EQ(sweepskin_asset_get_info(asset.get(), &info), SWEEPSKIN_OK);
    const size_t n = info.vertex_count;
    sweepskin_gpu_deformer* gpu_raw = nullptr;
    ASSERT_EQ(sweepskin_gpu_deformer_create(asset.get(), nullptr, &gpu_raw), SWEEPSKIN_OK)
        << sweepskin_last_error();
    const Owned<sweepskin_gpu_deformer> gpu(gpu_raw);
    sweepskin_scratch* scratch_raw = nullptr;
    ASSERT_EQ(sweepskin_scratch_create(asset.get(), &scratch_raw), SWEEPSKIN_OK);
    const Owned<sweepskin_scratch> scratch(scratch_raw);

    GLuint engine = 0;  // the engine's vertex buffer: a header, then 32-byte records
    glGenBuffers(1, &engine);
    const std::vector<uint8_t> filled(kOffset + n * kStride, kEngineByte);
    glBindBuffer(GL_ARRAY_BUFFER, engine);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(filled.size()), filled.data(), GL_DYNAMIC_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);

    for (const sweepskin_deformer deformer :
         {SWEEPSKIN_DEFORMER_LBS, SWEEPSKIN_DEFORMER_DQS, SWEEPSKIN_DEFORMER_SWEEP}) {
        SCOPED_TRACE(int(deformer));
        sweepskin_instance_desc desc;
        sweepskin_instance_desc_init(&desc);
        desc.deformer = deformer;
        sweepskin_instance* instance_raw = nullptr;
        ASSERT_EQ(sweepskin_instance_create(asset.get(), &desc, &instance_raw), SWEEPSKIN_OK);
        const Owned<sweepskin_instance> instance(instance_raw);
        EXPECT_EQ(sweepskin_gpu_deformer_update(gpu.get(), instance.get(), scratch.get()),
                  SWEEPSKIN_WRONG_STATE);
        ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, 0.6f), SWEEPSKIN_OK);
        ASSERT_EQ(sweepskin_instance_update(instance.get(), scratch.get()), SWEEPSKIN_OK);
        std::vector<float> cpu(6 * n);
        ASSERT_EQ(sweepskin_instance_deform(instance.get(), scratch.get(), cpu.data(),
                                            cpu.size() * 4, 0, n),
                  SWEEPSKIN_OK);

        ASSERT_EQ(sweepskin_gpu_deformer_bind_output(gpu.get(), 0, 0, 0), SWEEPSKIN_OK)
            << sweepskin_last_error();
        ASSERT_EQ(sweepskin_gpu_deformer_update(gpu.get(), instance.get(), scratch.get()),
                  SWEEPSKIN_OK)
            << sweepskin_last_error();
        uint32_t own = 0;
        size_t stride = 0;
        ASSERT_EQ(sweepskin_gpu_deformer_output(gpu.get(), &own, &stride), SWEEPSKIN_OK);
        EXPECT_EQ(stride, 24u);
        const std::vector<uint8_t> mine = sweepskin::testing::read_buffer(own, n * stride);
        EXPECT_LT(largest_difference(mine.data(), stride, cpu, n), 1e-5f * info.height);

        ASSERT_EQ(sweepskin_gpu_deformer_bind_output(gpu.get(), engine, kOffset, kStride),
                  SWEEPSKIN_OK)
            << sweepskin_last_error();
        ASSERT_EQ(sweepskin_gpu_deformer_update(gpu.get(), instance.get(), scratch.get()),
                  SWEEPSKIN_OK);
        const std::vector<uint8_t> theirs = sweepskin::testing::read_buffer(engine, filled.size());
        EXPECT_LT(largest_difference(theirs.data() + kOffset, kStride, cpu, n),
                  1e-5f * info.height);
        for (size_t b = 0; b < kOffset; ++b) ASSERT_EQ(theirs[b], kEngineByte);
        for (size_t v = 0; v < n; ++v)
            for (size_t b = 24; b < kStride; ++b)
                ASSERT_EQ(theirs[kOffset + v * kStride + b], kEngineByte);
    }
    EXPECT_EQ(sweepskin_gpu_deformer_bind_output(gpu.get(), engine, kOffset + 4, kStride),
              SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_gpu_deformer_bind_output(gpu.get(), engine, 0, 10),
              SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_gpu_deformer_update(gpu.get(), nullptr, scratch.get()),
              SWEEPSKIN_INVALID_HANDLE);
    glDeleteBuffers(1, &engine);
}

}  // namespace
