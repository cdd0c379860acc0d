// The whole-character API: jobs over vertex ranges across primitives write what one job over the
// character writes, a crowd of characters sharing one asset on threads writes what each writes
// alone, every deformer fills the caller's layout and nothing else, and validate()
// refuses layouts, ranges and frames that do not fit before writing anything.
#include "sweepskin/character.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "sweepskin/baker/bake.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

constexpr size_t kStride = 32, kNormal = 16;  // bytes 12..16 and 28..32 are the engine's
constexpr uint8_t kEngineByte = 0xA5;

// The synthetic humanoid with each mesh on its own skin (several instances and primitives),
// baked, with its left elbow bent and its left wrist twisted.
struct Posed {
    SweepAsset asset;
    std::shared_ptr<SweepRig> rig;
};

const Posed& posed() {
    static const Posed p = [] {
        Posed out;
        baker::BakeReport report;
        std::string error;
        const Scene scene = testing::make_character_with_disagreeing_skins(
            glm::translate(glm::mat4(1.0f), glm::vec3(0.01f, 0.03f, -0.02f)));
        EXPECT_TRUE(baker::bake(scene, {}, &out.asset, &report, &error)) << error;
        out.rig = make_sweep_rig(out.asset, &error);
        EXPECT_TRUE(out.rig) << error;
        return out;
    }();
    return p;
}

Character bent(Deformer deformer, SweepState* frame) {
    const Posed& p = posed();
    Character c;
    std::string error;
    EXPECT_TRUE(make_character(p.asset, p.rig, deformer, &c, &error)) << error;
    set_bind_pose(p.asset.scene, c.pose);
    const Skeleton& skeleton = p.asset.scene.skeleton;
    c.pose.locals[skeleton.find("lowerarm.l")].rotation *=
        glm::angleAxis(glm::radians(100.0f), glm::vec3(0, 0, 1));
    c.pose.locals[skeleton.find("hand.l")].rotation *=
        glm::angleAxis(glm::radians(120.0f), glm::vec3(0, 1, 0));
    EXPECT_TRUE(update_character(c, frame));
    return c;
}

std::vector<uint8_t> engine_buffer(const Scene& scene) {
    return std::vector<uint8_t>(vertex_count(scene) * kStride, kEngineByte);
}

TEST(CharacterJob, RangesAcrossPrimitivesOnThreadsGiveTheWholeCharacter) {
    const Scene& scene = posed().asset.scene;
    ASSERT_GT(scene.instances.size(), 1u);
    const std::vector<OutputPrimitive> layout = interleaved_layout(scene, kStride, 0, kNormal);
    const size_t n = vertex_count(scene);
    for (const Deformer deformer : {Deformer::lbs, Deformer::dqs, Deformer::sweep}) {
        SCOPED_TRACE(deformer_name(deformer));
        const SweepStatePtr frame = make_sweep_state(posed().asset);
        const Character c = bent(deformer, frame.get());
        std::vector<uint8_t> whole = engine_buffer(scene), split = whole;
        ASSERT_TRUE(deform_character(c, frame.get(), layout, whole.data(), whole.size()));
        // Seven uneven ranges, none on a primitive's or a block's boundary.
        const size_t cuts[] = {0, 3, n / 7 + 1, n / 3, n / 2 + 5, 2 * n / 3 + 2, n - 9, n};
        std::vector<std::thread> threads;
        for (size_t k = 0; k + 1 < std::size(cuts); ++k)
            threads.emplace_back([&, k] {
                CharacterJob job;
                job.character = &c, job.frame = frame.get();
                job.first = cuts[k], job.count = cuts[k + 1] - cuts[k];
                job.layout = layout, job.output = split.data(), job.output_size = split.size();
                EXPECT_TRUE(job.run());
            });
        for (std::thread& t : threads) t.join();
        EXPECT_EQ(std::memcmp(split.data(), whole.data(), whole.size()), 0);
        // The engine's bytes are left alone, and every vertex was written.
        size_t untouched = 0, written = 0;
        for (size_t v = 0; v < n; ++v) {
            const uint8_t* record = &whole[v * kStride];
            for (size_t b : {12, 13, 14, 15, 28, 29, 30, 31}) untouched += record[b] == kEngineByte;
            float normal[3];
            std::memcpy(normal, record + kNormal, sizeof normal);
            written += std::abs(std::hypot(normal[0], normal[1], normal[2]) - 1.0f) < 1e-4f;
        }
        EXPECT_EQ(untouched, 8 * n);
        EXPECT_EQ(written, n);
    }
}

// A crowd: characters of one asset and rig, each with its own pose, shape and deformer, made,
// updated and deformed on threads of their own at once write what each writes alone.
TEST(Crowd, CharactersOnThreadsShareOneAssetAndRig) {
    const Posed& p = posed();
    const Scene& scene = p.asset.scene;
    const std::vector<OutputPrimitive> layout = interleaved_layout(scene, kStride, 0, kNormal);
    const auto draw = [&](size_t k, std::vector<uint8_t>* out) {
        const Deformer deformers[] = {Deformer::sweep, Deformer::lbs, Deformer::dqs};
        Character c;
        std::string error;
        ASSERT_TRUE(make_character(p.asset, p.rig, deformers[k % 3], &c, &error)) << error;
        set_bind_pose(scene, c.pose);
        c.pose.locals[scene.skeleton.find("lowerarm.l")].rotation *=
            glm::angleAxis(glm::radians(15.0f * float(k)), glm::vec3(0, 0, 1));
        c.shape.controls[k % c.shape.controls.size()].scale = 1.0f + 0.05f * float(k);
        c.shape.keep_volume = k % 2 == 0;
        const SweepStatePtr frame = make_sweep_state(p.asset);
        *out = engine_buffer(scene);
        ASSERT_TRUE(update_character(c, frame.get()));
        EXPECT_TRUE(deform_character(c, frame.get(), layout, out->data(), out->size()));
    };
    constexpr size_t kCharacters = 6;
    std::vector<std::vector<uint8_t>> alone(kCharacters), together(kCharacters);
    for (size_t k = 0; k < kCharacters; ++k) draw(k, &alone[k]);
    std::vector<std::thread> threads;
    for (size_t k = 0; k < kCharacters; ++k) threads.emplace_back(draw, k, &together[k]);
    for (std::thread& t : threads) t.join();
    for (size_t k = 0; k < kCharacters; ++k)
        EXPECT_TRUE(together[k] == alone[k]) << "character " << k;
}

// Degenerate joints an animation can give: a limb joint scaled to nothing or flattened (a hidden
// hand, a fuzzed file) and a bone of no length (two joints at one place). Every deformer collapses
// such a limb to finite positions and normals, never NaN.
TEST(Character, DegenerateJointsDeformToFiniteVertices) {
    const Posed& p = posed();
    const Scene& scene = p.asset.scene;
    const std::vector<OutputPrimitive> layout = interleaved_layout(scene, kStride, 0, kNormal);
    const SweepStatePtr frame = make_sweep_state(p.asset);
    const auto finite_after = [&](Deformer deformer, const std::function<void(ScenePose&)>& edit) {
        Character c = bent(deformer, frame.get());
        edit(c.pose);
        EXPECT_TRUE(update_character(c, frame.get()));
        std::vector<uint8_t> buffer = engine_buffer(scene);
        EXPECT_TRUE(deform_character(c, frame.get(), layout, buffer.data(), buffer.size()));
        for (size_t v = 0; v < vertex_count(scene); ++v) {
            float record[kStride / sizeof(float)];
            std::memcpy(record, buffer.data() + v * kStride, kStride);
            for (const int i : {0, 1, 2, 4, 5, 6})
                if (!std::isfinite(record[i])) return false;
        }
        return true;
    };
    for (const Deformer deformer : {Deformer::sweep, Deformer::lbs, Deformer::dqs}) {
        SCOPED_TRACE(::testing::Message() << "deformer " << int(deformer));
        for (const char* joint :
             {"upperarm.l", "lowerarm.l", "hand.l", "thigh.r", "calf.r", "foot.r"})
            for (const glm::vec3 scale :
                 {glm::vec3(0.0f), glm::vec3(1e-30f), glm::vec3(1, 0, 1), glm::vec3(0, 0, 1)})
                EXPECT_TRUE(finite_after(deformer,
                                         [&](ScenePose& pose) {
                                             pose.locals[scene.skeleton.find(joint)].scale = scale;
                                         }))
                    << joint << " scaled by " << scale.x << ", " << scale.y << ", " << scale.z;
        for (const char* joint : {"lowerarm.l", "hand.l", "calf.r", "foot.r"})
            EXPECT_TRUE(finite_after(deformer,
                                     [&](ScenePose& pose) {
                                         pose.locals[scene.skeleton.find(joint)].translation =
                                             glm::vec3(0.0f);
                                     }))
                << joint << " at its parent";
    }
}

TEST(CharacterJob, ValidateRefusesWhatDoesNotFitAndWritesNothing) {
    const Scene& scene = posed().asset.scene;
    const SweepStatePtr frame = make_sweep_state(posed().asset);
    const Character c = bent(Deformer::sweep, frame.get());
    const std::vector<OutputPrimitive> layout = interleaved_layout(scene, kStride, 0, kNormal);
    std::vector<uint8_t> buffer = engine_buffer(scene);
    CharacterJob job;
    job.character = &c, job.frame = frame.get(), job.count = vertex_count(scene);
    job.layout = layout, job.output = buffer.data(), job.output_size = buffer.size();
    ASSERT_TRUE(job.validate());

    std::vector<CharacterJob> bad(7, job);
    bad[0].output_size = buffer.size() - (kStride - kNormal - 12) - 1;  // the last normal's float
    bad[1].count = job.count + 1;                                       // past the last vertex
    bad[2].layout = Span<const OutputPrimitive>(layout.data(), layout.size() - 1);
    bad[3].frame = nullptr;  // the sweep needs its frame
    std::vector<OutputPrimitive> misaligned = layout;
    misaligned.back().offset += 2;
    bad[4].layout = misaligned;
    std::vector<OutputPrimitive> outside = layout;
    outside.back().normal = kStride;  // the last vertex's normal past the buffer
    bad[5].layout = outside;
    bad[6].character = nullptr;
    for (size_t i = 0; i < bad.size(); ++i) {
        SCOPED_TRACE(::testing::Message() << "case " << i);
        EXPECT_FALSE(bad[i].validate());
        EXPECT_FALSE(bad[i].run());
        EXPECT_EQ(buffer, engine_buffer(scene));  // nothing written
    }
    // Dual quaternion skinning needs the pose's dual quaternions, which update_character keeps.
    Character dqs = c;
    ASSERT_TRUE(set_deformer(dqs, Deformer::dqs));
    job.character = &dqs;
    EXPECT_FALSE(job.validate());
    ASSERT_TRUE(update_character(dqs, nullptr));
    EXPECT_TRUE(job.validate());
    // A skinning-only character cannot switch to the sweep.
    Character plain;
    std::string error;
    ASSERT_TRUE(make_character(posed().asset, nullptr, Deformer::lbs, &plain, &error));
    EXPECT_FALSE(set_deformer(plain, Deformer::sweep));
    EXPECT_FALSE(make_character(posed().asset, nullptr, Deformer::sweep, &plain, &error));
    EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace sweepskin
