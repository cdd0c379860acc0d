// Deformer::update and LatticeEvaluator::evaluate allocate nothing on the CPU side: this binary
// replaces the global operator new with a counting one (as tests/runtime/allocation_test.cpp
// does) and counts over frames after a first one, which lets the driver compile its kernel
// variants.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <glm/gtc/quaternion.hpp>

#include "gl_context.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/gpu/deformer.h"
#include "sweepskin/gpu/lattice_evaluator.h"
#include "synthetic_character.h"

namespace {
std::atomic<size_t> g_allocations{0};
}

void* operator new(size_t size) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
// The GL driver's LLVM allocates with the nothrow form and frees with plain delete, so that form
// must come from malloc too (AddressSanitizer reports the mismatch otherwise).
void* operator new(size_t size, const std::nothrow_t&) noexcept {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::malloc(size ? size : 1);
}
// GCC cannot see that the replaced operator new above is malloc-based and warns where inlined
// library code frees through these.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, size_t) noexcept {
    std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
    std::free(p);
}
#pragma GCC diagnostic pop

namespace sweepskin {
namespace {

TEST(GpuAllocation, FramesDoNotAllocate) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    SweepAsset asset;
    baker::BakeReport report;
    std::string error;
    ASSERT_TRUE(baker::bake(testing::make_character(), {}, &asset, &report, &error)) << error;
    const SweepRig rig = make_sweep_rig(asset);
    gpu::Deformer deformer;
    ASSERT_TRUE(gpu::Deformer::create(asset, rig, &deformer, &error)) << error;
    SweepShape shape = make_sweep_shape(asset);
    SweepState state = make_sweep_state(asset);
    shape.keep_volume = true;
    ScenePose pose = make_pose(asset.scene);
    pose.dual_quaternions = true;
    set_bind_pose(asset.scene, pose);
    const std::vector<Transform> bind_locals = pose.locals;
    const int32_t elbow = asset.scene.skeleton.find("lowerarm.l");
    const Lattice& lattice = asset.limbs[0].layers[0].lattice;
    const LatticePoints points = {{0.1f, 0.6f}, {0.2f, 0.9f}};
    gpu::LatticeEvaluator evaluator;
    ASSERT_TRUE(
        gpu::LatticeEvaluator::create(lattice.columns, lattice.cells, points, &evaluator, &error))
        << error;

    size_t before = 0;
    for (int frame = 0; frame < 10; ++frame) {
        if (frame == 1) before = g_allocations.load();
        pose.locals = bind_locals;  // same size: copies into the existing storage
        pose.locals[elbow].rotation =
            glm::angleAxis(0.15f * float(frame), glm::vec3(0, 0, 1)) * pose.locals[elbow].rotation;
        update_matrices(asset.scene, pose);
        update_sweep(asset, rig, pose, shape, state);
        ASSERT_TRUE(deformer.update(pose, state, gpu::Mode::sweep));
        ASSERT_TRUE(deformer.update(pose, state, gpu::Mode::lbs));
        ASSERT_TRUE(deformer.update(pose, state, gpu::Mode::dqs));
        ASSERT_TRUE(evaluator.evaluate(lattice));
    }
    EXPECT_EQ(g_allocations.load(), before);
    EXPECT_GT(g_allocations.load(), 0u);  // the counter is live
}

}  // namespace
}  // namespace sweepskin
