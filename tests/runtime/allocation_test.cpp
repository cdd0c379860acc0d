// The per-frame path (sample, local-to-model, skin matrices, morph, skinning) must not allocate,
// and the readers refuse counts their input cannot hold before allocating for them. This binary
// replaces the global operator new with a counting one to prove it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <zlib.h>
#include <cstdlib>
#include <new>

#include "sweepskin/asset.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/baker/scan.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/internal/sweep_rig.h"
#include "sweepskin/scene.h"
#include "sweepskin/sweep_deformer.h"
#include "synthetic_character.h"

namespace {
std::atomic<size_t> g_allocations{0};
std::atomic<size_t> g_largest{0};  // the largest single allocation since a test reset it
}  // namespace

void* operator new(size_t size) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    for (size_t seen = g_largest.load();
         size > seen && !g_largest.compare_exchange_weak(seen, size);) {
    }
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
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
#pragma GCC diagnostic pop

namespace sweepskin {
namespace {

// Two joints, a skinned quad with a morph target, a rigid triangle on the second joint, and a
// clip animating rotation, translation and the morph weight.
Scene make_scene() {
    Scene s;
    s.skeleton.parents = {-1, 0, 1};
    s.skeleton.names = {"root", "a", "b"};
    s.skeleton.rest.resize(3);
    s.skeleton.rest[2].translation = glm::vec3(0, 1, 0);
    Primitive quad;
    quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0}};
    quad.normals.assign(4, glm::vec3(0, 0, 1));
    quad.indices = {0, 1, 2, 0, 2, 3};
    quad.influences = 4;
    quad.joints = {0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    quad.weights = {0.5f, 0.5f, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    quad.targets.push_back({std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)), {}, {}});
    Primitive tri;
    tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    tri.normals.assign(3, glm::vec3(0, 0, 1));
    tri.indices = {0, 1, 2};
    s.meshes = {{"quad", {quad}, {0.0f}}, {"tri", {tri}, {}}};
    s.skins = {{"skin", {1, 2}, {glm::mat4(1), glm::mat4(1)}}};
    s.instances = {{0, 0, 0, 0, 1}, {2, 1, -1, 1, 0}};
    s.rest_weights = {0.0f};
    Channel rot;
    rot.node = 2;
    rot.path = ChannelPath::rotation;
    rot.components = 4;
    rot.times = {0, 1};
    rot.values = {0, 0, 0, 1, 0, 0, 0.7071f, 0.7071f};
    Channel morph;
    morph.node = 0;
    morph.path = ChannelPath::weights;
    morph.components = 1;
    morph.times = {0, 1};
    morph.values = {0, 1};
    s.clips.push_back({"clip", 0, 1, {rot, morph}});
    return s;
}

TEST(Allocation, PerFramePathDoesNotAllocate) {
    const Scene scene = make_scene();
    ScenePose pose = make_pose(scene);
    std::vector<glm::vec3> quad_p(4), quad_n(4), tri_p(3), tri_n(3);
    const size_t before = g_allocations.load();
    for (int frame = 0; frame < 10; ++frame) {
        set_rest_pose(scene, pose);  // copies into existing capacity
        sample(scene.clips[0], float(frame) / 9.0f, pose.locals, pose.weights);
        update_matrices(scene, pose);
        ASSERT_TRUE(deform_primitive(scene, pose, 0, 0, {&quad_p[0].x}, {&quad_n[0].x}));
        ASSERT_TRUE(deform_primitive(scene, pose, 1, 0, {&tri_p[0].x}, {&tri_n[0].x}));
    }
    EXPECT_EQ(g_allocations.load(), before);
    // And it did real work: the morph weight pushed the skinned quad out of its plane.
    EXPECT_NEAR(quad_p[0].z, 1.0f, 1e-6f);
    EXPECT_NEAR(tri_p[1].y, 2.0f, 1e-3f);  // the rigid triangle turned 90 degrees with joint b
    EXPECT_GT(g_allocations.load(), 0u);   // the counter is live (gtest allocated before)
}

// A whole character's frame through the character API, with every deformer: posing, updating
// and deforming into the caller's interleaved buffer.
TEST(Allocation, CharacterFrameDoesNotAllocate) {
    SweepAsset asset;
    baker::BakeReport report;
    std::string error;
    ASSERT_TRUE(baker::bake(testing::make_character(), {}, &asset, &report, &error)) << error;
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    ASSERT_TRUE(rig) << error;
    Character character;
    ASSERT_TRUE(make_character(asset, rig, Deformer::sweep, &character, &error)) << error;
    character.shape.keep_volume = true;
    const SweepStatePtr frame = make_sweep_state(asset);
    const std::vector<OutputPrimitive> layout = interleaved_layout(asset.scene, 32, 0, 16);
    std::vector<float> vertices(8 * vertex_count(asset.scene));
    const int32_t elbow = asset.scene.skeleton.find("lowerarm.l");
    set_bind_pose(asset.scene, character.pose);
    const std::vector<Transform> bind_locals = character.pose.locals;
    const size_t before = g_allocations.load();
    for (const Deformer deformer : {Deformer::sweep, Deformer::lbs, Deformer::dqs}) {
        ASSERT_TRUE(set_deformer(character, deformer));
        for (int step = 0; step < 10; ++step) {
            character.pose.locals = bind_locals;  // same size: copies into the existing storage
            glm::quat& r = character.pose.locals[elbow].rotation;
            r = glm::angleAxis(0.15f * float(step), glm::vec3(0, 0, 1)) * r;
            ASSERT_TRUE(update_character(character, frame.get()));
            ASSERT_TRUE(deform_character(character, frame.get(), layout, vertices.data(),
                                         vertices.size() * sizeof(float)));
        }
        if (deformer == Deformer::sweep) {
            EXPECT_GT(frame->bulge[0], 0.0f);  // the elbow was bent and the volume option worked
        }
    }
    EXPECT_EQ(g_allocations.load(), before);
}

// The dual quaternion path: update_matrices converts the joints into the pose's own buffer and
// the job blends from it, so choosing it allocates nothing either.
TEST(Allocation, DualQuaternionSkinningDoesNotAllocate) {
    const Scene scene = make_scene();
    ScenePose pose = make_pose(scene);
    pose.dual_quaternions = true;
    std::vector<glm::vec3> dqs_p(4), dqs_n(4), lbs_p(4), lbs_n(4);
    const size_t before = g_allocations.load();
    for (int frame = 0; frame < 10; ++frame) {
        set_rest_pose(scene, pose);
        sample(scene.clips[0], float(frame) / 9.0f, pose.locals, pose.weights);
        update_matrices(scene, pose);
        ASSERT_TRUE(
            deform_primitive(scene, pose, 0, 0, {&dqs_p[0].x}, {&dqs_n[0].x}, Deformer::dqs));
    }
    EXPECT_EQ(g_allocations.load(), before);
    // And it did real work. Joint b's final skin matrix turns 90 degrees about the z axis through
    // (-0.5, 0.5); vertex 0, half on b, half on the still joint a, turns 45 degrees about it and
    // keeps its distance from it, where LBS pulls it in. Vertices 2 and 3 follow a alone.
    ASSERT_TRUE(deform_primitive(scene, pose, 0, 0, {&lbs_p[0].x}, {&lbs_n[0].x}));
    const auto from_centre = [](const glm::vec3& p) {
        return glm::length(glm::vec2(p) - glm::vec2(-0.5f, 0.5f));
    };
    EXPECT_NEAR(from_centre(dqs_p[0]), 0.70710678f, 1e-4f);  // sqrt(1/2)
    EXPECT_NEAR(from_centre(lbs_p[0]), 0.5f, 1e-4f);
    EXPECT_NEAR(dqs_p[0].z, 1.0f, 1e-6f);  // the morph target applied first
    for (size_t v = 2; v < 4; ++v) EXPECT_LT(glm::distance(dqs_p[v], lbs_p[v]), 1e-6f);
}

// Skinning alone does not pay for dual quaternions: without the pose's flag they are not kept,
// and asking for dual quaternion skinning is refused rather than using stale ones.
TEST(Allocation, DualQuaternionsOnlyWhenAskedFor) {
    const Scene scene = make_scene();
    ScenePose pose = make_pose(scene);
    update_matrices(scene, pose);
    std::vector<glm::vec3> out_p(4), out_n(4);
    EXPECT_TRUE(deform_primitive(scene, pose, 0, 0, {&out_p[0].x}, {&out_n[0].x}));
    EXPECT_FALSE(deform_primitive(scene, pose, 0, 0, {&out_p[0].x}, {&out_n[0].x}, Deformer::dqs));
    pose.dual_quaternions = true;
    update_matrices(scene, pose);
    EXPECT_TRUE(deform_primitive(scene, pose, 0, 0, {&out_p[0].x}, {&out_n[0].x}, Deformer::dqs));
}

// Inputs claiming a billion vertices in a few bytes (a glTF accessor, a sparse one, a PLY header,
// an asset's mesh count) are refused with their one sentence, and nothing near the claim is
// allocated: every reader checks its counts against what the input holds first.
TEST(Limits, HugeCountsAreRefusedBeforeAllocating) {
    constexpr size_t kMostAllowed = 16u << 20;  // far below any claim here
    const auto refused = [&](const char* what, auto&& load) {
        g_largest = 0;
        std::string error;
        EXPECT_FALSE(load(&error)) << what;
        EXPECT_FALSE(error.empty()) << what;
        EXPECT_LT(g_largest.load(), kMostAllowed) << what << ": " << error;
    };
    const std::string triangle = R"({"asset": {"version": "2.0"}, "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
                                 std::string(48, 'A') + R"("}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": COUNT, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 1]SPARSE}]})";
    const auto gltf = [&](const std::string& count, const std::string& sparse) {
        std::string text = triangle;
        text.replace(text.find("COUNT"), 5, count);
        text.replace(text.find("SPARSE"), 6, sparse);
        return std::vector<uint8_t>(text.begin(), text.end());
    };
    Scene scene;
    refused("a glTF accessor of a billion", [&](std::string* error) {
        return gltf::load_from_memory(gltf("1000000000", ""), "huge.gltf", "", &scene, error);
    });
    refused("a sparse glTF accessor of a billion", [&](std::string* error) {
        return gltf::load_from_memory(
            gltf("3", R"(, "sparse": {"count": 1000000000, "indices": {"bufferView": 0,
                 "componentType": 5125}, "values": {"bufferView": 0}})"),
            "sparse.gltf", "", &scene, error);
    });
    const std::string ply = ::testing::TempDir() + "huge.ply";
    std::ofstream(ply) << "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n1 0 0\n";
    baker::ScanGeometry scan;
    refused("a PLY of a billion points",
            [&](std::string* error) { return baker::load_scan(ply, &scan, error); });
    // An asset whose MESH section claims a billion meshes: the CRC is of the bytes as written.
    SweepAsset asset;
    std::vector<uint8_t> bytes = serialize_asset(asset);
    const uint32_t billion = 1000000000;
    for (size_t entry = 32; entry < 32 + 32 * 9; entry += 32)
        if (std::memcmp(&bytes[entry], "MESH", 4) == 0) {
            uint64_t offset, stored, inflated = 0;
            std::memcpy(&offset, &bytes[entry + 8], 8), std::memcpy(&stored, &bytes[entry + 16], 8);
            std::memcpy(&bytes[entry + 24], &inflated, 8);  // store it raw
            ASSERT_GE(stored, 4u);
            std::memcpy(&bytes[offset], &billion, 4);
            const uint32_t crc = uint32_t(crc32(0L, &bytes[offset], uInt(stored)));
            std::memcpy(&bytes[entry + 4], &crc, 4);
        }
    SweepAsset out;
    refused("an asset of a billion meshes", [&](std::string* error) {
        return deserialize_asset(bytes, "huge.sweep", &out, error);
    });
}

}  // namespace
}  // namespace sweepskin
