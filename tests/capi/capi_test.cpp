// The C API against the C++ API it wraps: the same vertices for every deformer, pose source and
// shape control, ranges on threads, and every misuse a status with one sentence, writing nothing.
#include "sweepskin/sweepskin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>
#include "cpu_frame.h"

#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/transform.h"

namespace {

using sweepskin_c::Owned;

const std::string kSweep = SWEEPSKIN_TEST_DATA "/RiggedFigure.v3.sweep";
const std::string kGlb = SWEEPSKIN_TEST_DATA "/RiggedFigure.glb";
constexpr size_t kStride = 32;  // bytes 24..32 of each record are the engine's
constexpr uint8_t kEngineByte = 0xA5;
constexpr float kTime = 0.6f;

std::vector<uint8_t> read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Owned<sweepskin_asset> load(const std::string& path) {
    sweepskin_asset* asset = nullptr;
    EXPECT_EQ(sweepskin_asset_load_file(path.c_str(), &asset), SWEEPSKIN_OK)
        << sweepskin_last_error();
    return Owned<sweepskin_asset>(asset);
}

size_t vertex_count(const sweepskin_asset* asset) {
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    EXPECT_EQ(sweepskin_asset_get_info(asset, &info), SWEEPSKIN_OK);
    return info.vertex_count;
}

Owned<sweepskin_instance> instance_of(const sweepskin_asset* asset, sweepskin_deformer deformer) {
    sweepskin_instance_desc desc;
    sweepskin_instance_desc_init(&desc);
    desc.deformer = deformer;
    desc.format.stride = kStride;
    sweepskin_instance* instance = nullptr;
    EXPECT_EQ(sweepskin_instance_create(asset, &desc, &instance), SWEEPSKIN_OK)
        << sweepskin_last_error();
    return Owned<sweepskin_instance>(instance);
}

Owned<sweepskin_scratch> scratch_of(const sweepskin_asset* asset) {
    sweepskin_scratch* scratch = nullptr;
    EXPECT_EQ(sweepskin_scratch_create(asset, &scratch), SWEEPSKIN_OK) << sweepskin_last_error();
    return Owned<sweepskin_scratch>(scratch);
}

std::vector<uint8_t> deformed(const sweepskin_asset* asset, sweepskin_instance* instance,
                              sweepskin_scratch* scratch) {
    std::vector<uint8_t> out(vertex_count(asset) * kStride, kEngineByte);
    EXPECT_EQ(sweepskin_instance_update(instance, scratch), SWEEPSKIN_OK) << sweepskin_last_error();
    EXPECT_EQ(sweepskin_instance_deform(instance, scratch, out.data(), out.size(), 0,
                                        vertex_count(asset)),
              SWEEPSKIN_OK)
        << sweepskin_last_error();
    return out;
}

// The same character through the C++ API: `edit` changes it after the clip.
template <typename Edit>
std::vector<uint8_t> cpp_deformed(sweepskin::Deformer deformer, Edit&& edit) {
    using namespace sweepskin;
    SweepAsset asset;
    std::string error;
    EXPECT_TRUE(load_asset(kSweep, &asset, &error)) << error;
    Character character;
    EXPECT_TRUE(make_character(asset, make_sweep_rig(asset, &error), deformer, &character, &error));
    const SweepStatePtr frame = make_sweep_state(asset);
    pose_clip(character, 0, kTime);
    edit(asset, character);
    EXPECT_TRUE(update_character(character, frame.get()));
    std::vector<uint8_t> out(vertex_count(asset.scene) * kStride, kEngineByte);
    EXPECT_TRUE(deform_character(character, frame.get(),
                                 interleaved_layout(asset.scene, kStride, 0, 12), out.data(),
                                 out.size()));
    return out;
}
std::vector<uint8_t> cpp_deformed(sweepskin::Deformer deformer) {
    return cpp_deformed(deformer, [](const sweepskin::SweepAsset&, sweepskin::Character&) {});
}

// One sentence naming `name`, as every error is.
void expect_sentence_naming(const std::string& name) {
    const std::string error = sweepskin_last_error();
    EXPECT_EQ(error.rfind(name, 0), 0u) << error;
    EXPECT_EQ(error.back(), '.') << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST(CApi, VersionIsTheProjects) {
    EXPECT_STREQ(sweepskin_version(), SWEEPSKIN_EXPECTED_VERSION);
    EXPECT_STREQ(sweepskin_status_name(SWEEPSKIN_INVALID_HANDLE), "INVALID_HANDLE");
}

TEST(CApi, FileAndMemoryGiveTheAssetTheCppApiLoads) {
    sweepskin::SweepAsset cpp;
    std::string error;
    ASSERT_TRUE(sweepskin::load_asset(kSweep, &cpp, &error)) << error;
    const std::vector<uint8_t> bytes = read_bytes(kSweep);
    sweepskin_asset* from_memory = nullptr;
    ASSERT_EQ(sweepskin_asset_load_memory(bytes.data(), bytes.size(), "figure.sweep", &from_memory),
              SWEEPSKIN_OK)
        << sweepskin_last_error();
    const Owned<sweepskin_asset> memory(from_memory), file = load(kSweep);
    for (const sweepskin_asset* asset : {memory.get(), file.get()}) {
        sweepskin_asset_info info;
        sweepskin_asset_info_init(&info);
        ASSERT_EQ(sweepskin_asset_get_info(asset, &info), SWEEPSKIN_OK);
        EXPECT_EQ(info.vertex_count, sweepskin::vertex_count(cpp.scene));
        EXPECT_EQ(info.joint_count, cpp.scene.skeleton.size());
        EXPECT_EQ(info.clip_count, 1u);
        EXPECT_EQ(info.limb_count, 4u);
        EXPECT_EQ(info.height, cpp.height);
        uint32_t index = 99;
        ASSERT_EQ(sweepskin_asset_find_limb(asset, "leg_left", &index), SWEEPSKIN_OK);
        EXPECT_EQ(cpp.limbs[index].name, "leg_left");
        EXPECT_EQ(sweepskin_asset_find_joint(asset, "no such joint", &index), SWEEPSKIN_NOT_FOUND);
        EXPECT_EQ(sweepskin_asset_find_clip(asset, "no such clip", &index), SWEEPSKIN_NOT_FOUND);
        expect_sentence_naming(asset == file.get() ? kSweep : "figure.sweep");
        ASSERT_EQ(sweepskin_asset_find_clip(asset, "animation_0", &index), SWEEPSKIN_OK);
        const char* name = nullptr;
        float start = -1, duration = -1;
        ASSERT_EQ(sweepskin_asset_clip(asset, index, &name, &start, &duration), SWEEPSKIN_OK);
        EXPECT_STREQ(name, "animation_0");
        EXPECT_EQ(duration, cpp.scene.clips[0].duration);
    }
    // Its joints by name: the fixture's are unnamed, so one is named here.
    const int32_t elbow = cpp.limbs[0].joints[1];
    cpp.scene.skeleton.names[size_t(elbow)] = "elbow";
    const std::vector<uint8_t> named = sweepskin::serialize_asset(cpp);
    sweepskin_asset* raw = nullptr;
    ASSERT_EQ(sweepskin_asset_load_memory(named.data(), named.size(), nullptr, &raw), SWEEPSKIN_OK);
    const Owned<sweepskin_asset> with_names(raw);
    uint32_t joint = 0;
    ASSERT_EQ(sweepskin_asset_find_joint(with_names.get(), "elbow", &joint), SWEEPSKIN_OK);
    EXPECT_EQ(joint, uint32_t(elbow));
    // A shorter info struct of an older caller gets its fields only.
    struct {
        size_t struct_size;
        size_t vertex_count;
        uint32_t guard;
    } old = {sizeof(size_t) * 2, 0, 0xdeadbeef};
    ASSERT_EQ(sweepskin_asset_get_info(file.get(), reinterpret_cast<sweepskin_asset_info*>(&old)),
              SWEEPSKIN_OK);
    EXPECT_EQ(old.vertex_count, sweepskin::vertex_count(cpp.scene));
    EXPECT_EQ(old.guard, 0xdeadbeef);
}

TEST(CApi, EveryDeformerWritesWhatTheCppApiWrites) {
    const Owned<sweepskin_asset> asset = load(kSweep);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    const std::pair<sweepskin_deformer, sweepskin::Deformer> deformers[] = {
        {SWEEPSKIN_DEFORMER_LBS, sweepskin::Deformer::lbs},
        {SWEEPSKIN_DEFORMER_DQS, sweepskin::Deformer::dqs},
        {SWEEPSKIN_DEFORMER_SWEEP, sweepskin::Deformer::sweep}};
    for (const auto& [c, cpp] : deformers) {
        SCOPED_TRACE(int(c));
        const Owned<sweepskin_instance> instance = instance_of(asset.get(), c);
        const std::vector<uint8_t> rest = deformed(asset.get(), instance.get(), scratch.get());
        ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, kTime), SWEEPSKIN_OK);
        const std::vector<uint8_t> posed = deformed(asset.get(), instance.get(), scratch.get());
        EXPECT_EQ(posed, cpp_deformed(cpp));
        EXPECT_NE(posed, rest);
        ASSERT_EQ(sweepskin_instance_pose_rest(instance.get()), SWEEPSKIN_OK);
        EXPECT_EQ(deformed(asset.get(), instance.get(), scratch.get()), rest);
    }
}

TEST(CApi, ShapeControlsAndTheVolumeOptionShapeTheSweep) {
    const Owned<sweepskin_asset> asset = load(kSweep);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    const Owned<sweepskin_instance> instance = instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP);
    ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, kTime), SWEEPSKIN_OK);
    const std::vector<uint8_t> plain = deformed(asset.get(), instance.get(), scratch.get());
    uint32_t arm = 0;
    ASSERT_EQ(sweepskin_asset_find_limb(asset.get(), "arm_left", &arm), SWEEPSKIN_OK);
    sweepskin_limb_controls controls;
    sweepskin_limb_controls_init(&controls);
    controls.scale = 1.3f;
    controls.muscle = 0.4f;
    ASSERT_EQ(sweepskin_instance_set_limb_controls(instance.get(), arm, &controls), SWEEPSKIN_OK);
    ASSERT_EQ(sweepskin_instance_set_keep_volume(instance.get(), 0), SWEEPSKIN_OK);
    const std::vector<uint8_t> shaped = deformed(asset.get(), instance.get(), scratch.get());
    EXPECT_NE(shaped, plain);
    EXPECT_EQ(shaped, cpp_deformed(sweepskin::Deformer::sweep,
                                   [&](const sweepskin::SweepAsset&, sweepskin::Character& c) {
                                       c.shape.controls[arm].scale = 1.3f;
                                       c.shape.controls[arm].muscle = 0.4f;
                                       c.shape.keep_volume = false;
                                   }));
    controls.scale = 11.0f;
    EXPECT_EQ(sweepskin_instance_set_limb_controls(instance.get(), arm, &controls),
              SWEEPSKIN_INVALID_ARGUMENT);
    controls.scale = NAN;
    EXPECT_EQ(sweepskin_instance_set_limb_controls(instance.get(), arm, &controls),
              SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_instance_set_limb_controls(instance.get(), 4, &controls),
              SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(deformed(asset.get(), instance.get(), scratch.get()), shaped);
}

TEST(CApi, JointMatricesPoseAsTheClipsLocalsDo) {
    const Owned<sweepskin_asset> asset = load(kSweep);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    const Owned<sweepskin_instance> instance = instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP);
    // The clip's locals as matrices, 80 bytes apart.
    sweepskin::SweepAsset cpp;
    std::string error;
    ASSERT_TRUE(sweepskin::load_asset(kSweep, &cpp, &error));
    sweepskin::Character character;
    ASSERT_TRUE(
        sweepskin::make_character(cpp, nullptr, sweepskin::Deformer::lbs, &character, &error));
    sweepskin::pose_clip(character, 0, kTime);
    const size_t joints = character.pose.locals.size(), stride = 80;
    std::vector<float> matrices(joints * stride / sizeof(float));
    for (size_t j = 0; j < joints; ++j) {
        const glm::mat4 m = sweepskin::to_matrix(character.pose.locals[j]);
        std::memcpy(&matrices[j * stride / sizeof(float)], &m, sizeof m);
    }
    ASSERT_EQ(sweepskin_instance_set_locals(instance.get(), matrices.data(), joints, stride),
              SWEEPSKIN_OK)
        << sweepskin_last_error();
    const std::vector<uint8_t> from_matrices = deformed(asset.get(), instance.get(), scratch.get());
    ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, kTime), SWEEPSKIN_OK);
    const std::vector<uint8_t> from_clip = deformed(asset.get(), instance.get(), scratch.get());
    float largest = 0;
    for (size_t v = 0; v < from_clip.size() / kStride; ++v)
        for (size_t k = 0; k < 6; ++k) {
            float a, b;
            std::memcpy(&a, &from_matrices[v * kStride + 4 * k], 4);
            std::memcpy(&b, &from_clip[v * kStride + 4 * k], 4);
            largest = std::max(largest, std::abs(a - b));
        }
    EXPECT_LT(largest, 1e-5f * cpp.height);
    // A projective matrix is refused and the pose stays.
    matrices[3] = 0.5f;
    EXPECT_EQ(sweepskin_instance_set_locals(instance.get(), matrices.data(), joints, stride),
              SWEEPSKIN_INVALID_ARGUMENT);
    expect_sentence_naming(kSweep);
    EXPECT_EQ(deformed(asset.get(), instance.get(), scratch.get()), from_clip);
    EXPECT_EQ(sweepskin_instance_set_locals(instance.get(), matrices.data(), joints - 1, stride),
              SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_instance_set_locals(instance.get(), matrices.data(), joints, 60),
              SWEEPSKIN_INVALID_ARGUMENT);
}

TEST(CApi, PlanarStreamsHoldWhatInterleavedRecordsHold) {
    const Owned<sweepskin_asset> asset = load(kSweep);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    const Owned<sweepskin_instance> instance = instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP);
    ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, kTime), SWEEPSKIN_OK);
    const std::vector<uint8_t> records = deformed(asset.get(), instance.get(), scratch.get());
    const size_t n = vertex_count(asset.get());
    sweepskin_vertex_format planar;
    sweepskin_vertex_format_init(&planar);
    planar.stride = 12;
    planar.normal = 12 * n;
    ASSERT_EQ(sweepskin_instance_set_vertex_format(instance.get(), &planar), SWEEPSKIN_OK);
    std::vector<float> streams(6 * n);
    ASSERT_EQ(sweepskin_instance_deform(instance.get(), scratch.get(), streams.data(),
                                        streams.size() * sizeof(float), 0, n),
              SWEEPSKIN_OK)
        << sweepskin_last_error();
    for (size_t v = 0; v < n; ++v) {
        EXPECT_EQ(std::memcmp(&streams[3 * v], &records[v * kStride], 12), 0);
        EXPECT_EQ(std::memcmp(&streams[3 * (n + v)], &records[v * kStride + 12], 12), 0);
    }
}

TEST(CApi, TangentsGoWhereTheFormatPutsThem) {
    using namespace sweepskin;
    SweepAsset cpp;
    std::string error;
    ASSERT_TRUE(load_asset(kSweep, &cpp, &error)) << error;
    // The fixture has no UVs, so its tangents are made here: any unit ones across the normals.
    for (Mesh& mesh : cpp.scene.meshes)
        for (Primitive& p : mesh.primitives)
            for (const glm::vec3& n : p.normals) {
                const glm::vec3 axis =
                    std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
                p.tangents.push_back(glm::vec4(glm::normalize(glm::cross(n, axis)), 1.0f));
            }
    const std::vector<uint8_t> bytes = serialize_asset(cpp);
    sweepskin_asset* raw = nullptr;
    ASSERT_EQ(sweepskin_asset_load_memory(bytes.data(), bytes.size(), "tangents.sweep", &raw),
              SWEEPSKIN_OK);
    const Owned<sweepskin_asset> asset(raw);
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    ASSERT_EQ(sweepskin_asset_get_info(asset.get(), &info), SWEEPSKIN_OK);
    EXPECT_EQ(info.has_tangents, 1);
    sweepskin_instance_desc desc;
    sweepskin_instance_desc_init(&desc);
    desc.format.stride = 40;
    desc.format.tangent = 24;
    sweepskin_instance* instance = nullptr;
    ASSERT_EQ(sweepskin_instance_create(asset.get(), &desc, &instance), SWEEPSKIN_OK);
    const Owned<sweepskin_instance> owned(instance);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    ASSERT_EQ(sweepskin_instance_pose_clip(instance, 0, kTime), SWEEPSKIN_OK);
    ASSERT_EQ(sweepskin_instance_update(instance, scratch.get()), SWEEPSKIN_OK);
    std::vector<float> records(10 * info.vertex_count, 0.0f);
    ASSERT_EQ(sweepskin_instance_deform(instance, scratch.get(), records.data(), records.size() * 4,
                                        0, info.vertex_count),
              SWEEPSKIN_OK);

    const std::shared_ptr<SweepRig> rig = make_sweep_rig(cpp, &error);
    Character character;
    ASSERT_TRUE(make_character(cpp, rig, Deformer::sweep, &character, &error));
    const SweepStatePtr frame = make_sweep_state(cpp);
    pose_clip(character, 0, kTime);
    ASSERT_TRUE(update_character(character, frame.get()));
    const sweepskin::testing::Vertices expected =
        sweepskin::testing::deform_with_tangents(character, frame.get());
    size_t tangents = 0;
    for (size_t v = 0; v < info.vertex_count; ++v) {
        const glm::vec4 t(records[10 * v + 6], records[10 * v + 7], records[10 * v + 8],
                          records[10 * v + 9]);
        ASSERT_EQ(t, expected.tangents[v]) << v;
        tangents += t != glm::vec4(0.0f);
    }
    EXPECT_GT(tangents, info.vertex_count / 2);
}

TEST(CApi, AGlbCarryingTheSweepDeformsAsTheCppLoaderReadsIt) {
    using namespace sweepskin;
    SweepAsset cpp;
    bool baked = false;
    std::string error;
    ASSERT_TRUE(gltf::load_character(SWEEPSKIN_SWEEP_GLB, &cpp, &baked, &error)) << error;
    ASSERT_TRUE(baked);
    const Owned<sweepskin_asset> asset = load(SWEEPSKIN_SWEEP_GLB);
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    ASSERT_EQ(sweepskin_asset_get_info(asset.get(), &info), SWEEPSKIN_OK);
    EXPECT_EQ(info.limb_count, cpp.limbs.size());
    ASSERT_GT(info.limb_count, 0u);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    const Owned<sweepskin_instance> instance = instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP);
    ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, kTime), SWEEPSKIN_OK);
    const std::vector<uint8_t> ours = deformed(asset.get(), instance.get(), scratch.get());

    Character character;
    ASSERT_TRUE(
        make_character(cpp, make_sweep_rig(cpp, &error), Deformer::sweep, &character, &error));
    const SweepStatePtr frame = make_sweep_state(cpp);
    pose_clip(character, 0, kTime);
    ASSERT_TRUE(update_character(character, frame.get()));
    std::vector<uint8_t> theirs(ours.size(), kEngineByte);
    ASSERT_TRUE(deform_character(character, frame.get(),
                                 interleaved_layout(cpp.scene, kStride, 0, 12), theirs.data(),
                                 theirs.size()));
    EXPECT_EQ(ours, theirs);
}

TEST(CApi, AGltfCharacterSkinsAndRefusesTheSweep) {
    const Owned<sweepskin_asset> asset = load(kGlb);
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    ASSERT_EQ(sweepskin_asset_get_info(asset.get(), &info), SWEEPSKIN_OK);
    EXPECT_EQ(info.limb_count, 0u);
    sweepskin_instance* instance = nullptr;
    sweepskin_instance_desc desc;
    sweepskin_instance_desc_init(&desc);
    EXPECT_EQ(sweepskin_instance_create(asset.get(), &desc, &instance), SWEEPSKIN_UNSUPPORTED);
    expect_sentence_naming(kGlb);
    ASSERT_EQ(sweepskin_instance_create(asset.get(), nullptr, &instance), SWEEPSKIN_OK);
    const Owned<sweepskin_instance> owned(instance);
    EXPECT_EQ(sweepskin_instance_set_deformer(instance, SWEEPSKIN_DEFORMER_SWEEP),
              SWEEPSKIN_UNSUPPORTED);
    ASSERT_EQ(sweepskin_instance_pose_clip(instance, 0, kTime), SWEEPSKIN_OK);
    std::vector<float> out(6 * info.vertex_count);
    ASSERT_EQ(sweepskin_instance_update(instance, nullptr), SWEEPSKIN_OK);
    ASSERT_EQ(sweepskin_instance_deform(instance, nullptr, out.data(), out.size() * 4, 0,
                                        info.vertex_count),
              SWEEPSKIN_OK);
    for (const float f : out) ASSERT_TRUE(std::isfinite(f));
}

TEST(CApi, BadInputIsAStatusWithOneSentence) {
    sweepskin_asset* asset = nullptr;
    EXPECT_EQ(sweepskin_asset_load_file("/no/such/file.sweep", &asset), SWEEPSKIN_FILE_ERROR);
    expect_sentence_naming("/no/such/file.sweep");
    EXPECT_EQ(sweepskin_asset_load_file(SWEEPSKIN_TEST_DATA, &asset), SWEEPSKIN_FILE_ERROR);
    const char junk[] = "glTF but not really";
    EXPECT_EQ(sweepskin_asset_load_memory(junk, sizeof junk, "junk.glb", &asset),
              SWEEPSKIN_FORMAT_ERROR);
    expect_sentence_naming("junk.glb");
    std::vector<uint8_t> cut = read_bytes(kSweep);
    cut.resize(cut.size() / 2);
    EXPECT_EQ(sweepskin_asset_load_memory(cut.data(), cut.size(), "cut.sweep", &asset),
              SWEEPSKIN_FORMAT_ERROR);
    expect_sentence_naming("cut.sweep");
    EXPECT_EQ(asset, nullptr);
    EXPECT_EQ(sweepskin_asset_load_memory(nullptr, 10, "x", &asset), SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_asset_load_file(kSweep.c_str(), nullptr), SWEEPSKIN_INVALID_ARGUMENT);
}

TEST(CApi, MisusedHandlesAreReportedNotTrusted) {
    const Owned<sweepskin_asset> asset = load(kSweep), other = load(kSweep);
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    // A foreign pointer and null.
    EXPECT_EQ(
        sweepskin_instance_pose_clip(reinterpret_cast<sweepskin_instance*>(asset.get()), 0, 0),
        SWEEPSKIN_INVALID_HANDLE);
    EXPECT_EQ(sweepskin_asset_get_info(reinterpret_cast<sweepskin_asset*>(scratch.get()), nullptr),
              SWEEPSKIN_INVALID_HANDLE);
    EXPECT_EQ(sweepskin_instance_update(nullptr, scratch.get()), SWEEPSKIN_INVALID_HANDLE);
    EXPECT_EQ(sweepskin_instance_destroy(nullptr), SWEEPSKIN_OK);
    // A destroyed instance in memory the test still owns.
    size_t bytes = 0;
    ASSERT_EQ(sweepskin_instance_size(asset.get(), &bytes, nullptr), SWEEPSKIN_OK);
    alignas(16) static unsigned char memory[1 << 16];
    ASSERT_LE(bytes, sizeof memory);
    sweepskin_instance* instance = nullptr;
    EXPECT_EQ(
        sweepskin_instance_create_in_place(asset.get(), nullptr, memory + 8, bytes, &instance),
        SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(
        sweepskin_instance_create_in_place(asset.get(), nullptr, memory, bytes - 1, &instance),
        SWEEPSKIN_INVALID_ARGUMENT);
    ASSERT_EQ(sweepskin_instance_create_in_place(asset.get(), nullptr, memory, bytes, &instance),
              SWEEPSKIN_OK);
    const size_t n = vertex_count(asset.get());
    std::vector<uint8_t> out(n * 24, kEngineByte);
    const std::vector<uint8_t> untouched = out;
    EXPECT_EQ(sweepskin_instance_deform(instance, scratch.get(), out.data(), out.size(), 0, n),
              SWEEPSKIN_WRONG_STATE);
    expect_sentence_naming(kSweep);
    // A scratch of another asset, or one holding another instance's update.
    const Owned<sweepskin_scratch> foreign = scratch_of(other.get());
    EXPECT_EQ(sweepskin_instance_update(instance, foreign.get()), SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_instance_update(instance, nullptr), SWEEPSKIN_INVALID_HANDLE);
    ASSERT_EQ(sweepskin_instance_update(instance, scratch.get()), SWEEPSKIN_OK);
    const Owned<sweepskin_instance> second = instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP);
    ASSERT_EQ(sweepskin_instance_update(second.get(), scratch.get()), SWEEPSKIN_OK);
    EXPECT_EQ(sweepskin_instance_deform(instance, scratch.get(), out.data(), out.size(), 0, n),
              SWEEPSKIN_WRONG_STATE);
    ASSERT_EQ(sweepskin_instance_update(instance, scratch.get()), SWEEPSKIN_OK);
    // Ranges and buffers that do not fit write nothing.
    EXPECT_EQ(sweepskin_instance_deform(instance, scratch.get(), out.data(), out.size() - 1, 0, n),
              SWEEPSKIN_INVALID_ARGUMENT);
    expect_sentence_naming(kSweep);
    EXPECT_EQ(sweepskin_instance_deform(instance, scratch.get(), out.data(), out.size(), 1, n),
              SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(
        sweepskin_instance_deform(instance, scratch.get(), out.data() + 1, out.size() - 1, 0, 1),
        SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(out, untouched);
    EXPECT_EQ(sweepskin_instance_pose_clip(instance, 1, 0.0f), SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_instance_pose_clip(instance, 0, INFINITY), SWEEPSKIN_INVALID_ARGUMENT);
    EXPECT_EQ(sweepskin_instance_set_deformer(instance, sweepskin_deformer(3)),
              SWEEPSKIN_INVALID_ARGUMENT);
    sweepskin_vertex_format format;
    sweepskin_vertex_format_init(&format);
    format.stride = 26;
    EXPECT_EQ(sweepskin_instance_set_vertex_format(instance, &format), SWEEPSKIN_INVALID_ARGUMENT);
    format.stride = 24;
    format.normal = SWEEPSKIN_NO_ATTRIBUTE;
    format.tangent = 12;
    EXPECT_EQ(sweepskin_instance_set_vertex_format(instance, &format), SWEEPSKIN_INVALID_ARGUMENT);
    ASSERT_EQ(sweepskin_instance_destroy(instance), SWEEPSKIN_OK);
    EXPECT_EQ(sweepskin_instance_update(instance, scratch.get()), SWEEPSKIN_INVALID_HANDLE);
    EXPECT_EQ(sweepskin_instance_destroy(instance), SWEEPSKIN_INVALID_HANDLE);
    // The allocator stays while its blocks live.
    EXPECT_EQ(sweepskin_set_allocator(nullptr), SWEEPSKIN_WRONG_STATE);
}

// Deforms `instances` posed at different times, each updated into `scratch` and written.
std::vector<std::vector<uint8_t>> crowd(const sweepskin_asset* asset,
                                        const std::vector<sweepskin_instance*>& instances,
                                        sweepskin_scratch* scratch) {
    std::vector<std::vector<uint8_t>> out;
    for (size_t i = 0; i < instances.size(); ++i) {
        EXPECT_EQ(sweepskin_instance_pose_clip(instances[i], 0, 0.1f * float(i)), SWEEPSKIN_OK);
        out.push_back(deformed(asset, instances[i], scratch));
    }
    return out;
}

TEST(CApiThreads, RangesAndACrowdOnThreadsWriteWhatOneThreadWrites) {
    const Owned<sweepskin_asset> asset = load(kSweep);
    const size_t n = vertex_count(asset.get());
    const Owned<sweepskin_scratch> scratch = scratch_of(asset.get());
    const Owned<sweepskin_instance> instance = instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP);
    ASSERT_EQ(sweepskin_instance_pose_clip(instance.get(), 0, kTime), SWEEPSKIN_OK);
    const std::vector<uint8_t> whole = deformed(asset.get(), instance.get(), scratch.get());
    std::vector<uint8_t> split(whole.size(), kEngineByte);
    const size_t cuts[] = {0, 7, n / 3, n / 2 + 5, n};
    std::vector<std::thread> threads;
    for (size_t t = 0; t + 1 < std::size(cuts); ++t)
        threads.emplace_back([&, t] {
            EXPECT_EQ(sweepskin_instance_deform(instance.get(), scratch.get(), split.data(),
                                                split.size(), cuts[t], cuts[t + 1] - cuts[t]),
                      SWEEPSKIN_OK);
        });
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(split, whole);

    // Four threads, each with its scratch and three characters of the one asset.
    std::vector<Owned<sweepskin_instance>> owned;
    std::vector<sweepskin_instance*> instances;
    for (int i = 0; i < 3; ++i) {
        owned.push_back(instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP));
        instances.push_back(owned.back().get());
    }
    const std::vector<std::vector<uint8_t>> alone = crowd(asset.get(), instances, scratch.get());
    std::vector<std::vector<std::vector<uint8_t>>> results(4);
    std::vector<Owned<sweepskin_instance>> per_thread_owned[4];
    threads.clear();
    for (size_t t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            std::vector<sweepskin_instance*> mine;
            for (int i = 0; i < 3; ++i) {
                per_thread_owned[t].push_back(instance_of(asset.get(), SWEEPSKIN_DEFORMER_SWEEP));
                mine.push_back(per_thread_owned[t].back().get());
            }
            const Owned<sweepskin_scratch> own = scratch_of(asset.get());
            results[t] = crowd(asset.get(), mine, own.get());
        });
    for (std::thread& t : threads) t.join();
    for (const auto& r : results) EXPECT_EQ(r, alone);
}

}  // namespace
