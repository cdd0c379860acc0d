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
#include "sweepskin/character.h"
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
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    ASSERT_TRUE(rig) << error;
    gpu::ComputeDeformer deformer, with_tangents;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, *rig, &deformer, &error)) << error;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, *rig, &with_tangents, &error, {true})) << error;
    Character character;
    ASSERT_TRUE(make_character(asset, rig, Deformer::sweep, &character, &error)) << error;
    const SweepStatePtr sweep = make_sweep_state(asset);
    ScenePose& pose = character.pose;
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
        for (const Deformer d : {Deformer::sweep, Deformer::lbs, Deformer::dqs}) {
            character.deformer = d;
            ASSERT_TRUE(update_character(character, sweep.get()));
            ASSERT_TRUE(deformer.update(character, sweep.get()));
            ASSERT_TRUE(with_tangents.update(character, sweep.get()));
        }
        ASSERT_TRUE(evaluator.evaluate(lattice));
    }
    EXPECT_EQ(g_allocations.load(), before);
    EXPECT_GT(g_allocations.load(), 0u);  // the counter is live
}

}  // namespace
}  // namespace sweepskin
