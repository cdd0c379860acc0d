// The GL compute backend against the CPU runtime: every fixture in tests/data and the synthetic
// humanoid, baked, through clip frames, bent and twisted limbs, morph weights and the sweep's
// shape controls, in every mode (linear blend and dual quaternion skinning, the sweep); the GPU
// output must match the CPU output to 1e-5 of the character's height (or of the posed frame's
// extent where that is larger, see compare()). Without an OpenGL 4.3 context every test skips and
// says why.
#include "sweepskin/gpu/deformer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "cpu_frame.h"
#include "gl_context.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/internal/sweep_rig.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

constexpr float kPositionTolerance = 1e-5f;  // of the character's height
constexpr float kNormalTolerance = 1e-4f;    // unit normals

using Frame = testing::Vertices;
using testing::character_in;

// Every vertex of the character through the CPU backend, in the GPU output's order.
Frame cpu_frame(const SweepAsset& asset, const SweepRig* rig, const ScenePose& pose,
                Deformer deformer, const SweepState* frame = nullptr) {
    return testing::deform_on_cpu(character_in(asset, rig, pose, deformer), frame);
}

// The GPU's frame of the same.
bool gpu_update(gpu::ComputeDeformer& gpu, const SweepAsset& asset, const SweepRig* rig,
                const ScenePose& pose, Deformer deformer, const SweepState* frame = nullptr) {
    return gpu.update(character_in(asset, rig, pose, deformer), frame);
}

// A scene as an asset without limbs, for plain skinning.
SweepAsset scene_asset(const Scene& scene) {
    SweepAsset asset;
    asset.scene = scene;
    return asset;
}

// Largest extent of the points' bounding box.
float extent(const std::vector<glm::vec3>& points) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 size = hi - lo;
    return std::max({size.x, size.y, size.z});
}

// The extent at the bind pose: what the baker calls the height.
float bind_height(const Scene& scene) {
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    return extent(cpu_frame(scene_asset(scene), nullptr, pose, Deformer::lbs).positions);
}

void rotate(ScenePose& pose, int32_t node, const glm::vec3& axis, float degrees) {
    Transform& t = pose.locals[node];
    t.rotation = t.rotation * glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
}

// The poses both backends go through: the bind pose (each skin at its own); frames across the first
// and the last clip; with limbs, elbows and knees bent to 30, 90 and 150 degrees about two axes and
// the wrists and ankles twisted; without, every joint turned a little; and, where the character has
// morph targets, a clip frame with every weight set.
std::vector<ScenePose> test_poses(const Scene& scene, const SweepAsset* asset) {
    std::vector<ScenePose> poses;
    const auto add = [&](ScenePose pose) {
        pose.dual_quaternions = true;  // for Deformer::dqs
        update_matrices(scene, pose);
        poses.push_back(std::move(pose));
    };
    ScenePose bind = make_pose(scene);
    set_bind_pose_per_skin(scene, bind);  // the bent poses below turn each skin's own skeleton
    add(bind);
    std::vector<const Clip*> clips;
    if (!scene.clips.empty()) clips.push_back(&scene.clips.front());
    if (scene.clips.size() > 1) clips.push_back(&scene.clips.back());
    for (const Clip* clip : clips)
        for (int k = 0; k < 4; ++k) {
            ScenePose pose = make_pose(scene);
            sample(*clip, clip->start + clip->duration * float(k) / 3.0f, pose.locals,
                   pose.weights);
            add(pose);
        }
    if (asset && !asset->limbs.empty()) {
        for (float degrees : {30.0f, 90.0f, 150.0f})
            for (const glm::vec3& axis : {glm::vec3(1, 0, 0), glm::vec3(0, 0, 1)}) {
                ScenePose pose = bind;
                for (const Limb& limb : asset->limbs) {
                    rotate(pose, limb.joints[1], axis, degrees);
                    rotate(pose, limb.joints[2], glm::vec3(0, 1, 0), degrees / 2);
                }
                add(pose);
            }
    } else {
        ScenePose pose = bind;
        for (size_t j = 0; j < scene.skeleton.size(); ++j)
            rotate(pose, int32_t(j), glm::vec3(1, 1, 0), 15.0f);
        add(pose);
    }
    if (!scene.rest_weights.empty()) {
        ScenePose pose = poses.back();
        for (size_t w = 0; w < pose.weights.size(); ++w)
            pose.weights[w] = 0.25f + 0.5f * float(w % 2);
        add(pose);
    }
    return poses;
}

struct Difference {
    double position = 0, normal = 0;  // largest |gpu - cpu|, positions as a fraction of the scale

    void include(const Difference& d) {
        position = std::max(position, d.position), normal = std::max(normal, d.normal);
    }
};

// Float rounding grows with the coordinates, so the scale is the larger of the character's height
// and the frame's own extent: RobotExpressive's clips play it about 70 times its bind-pose size
// (the stored node pose scales its armature).
Difference compare(const Frame& cpu, const gpu::ComputeDeformer& deformer, float height) {
    Frame g;
    EXPECT_TRUE(deformer.read_back(&g.positions, &g.normals));
    const float scale = std::max(height, extent(cpu.positions));
    Difference d;
    EXPECT_EQ(g.positions.size(), cpu.positions.size());
    for (size_t v = 0; v < std::min(g.positions.size(), cpu.positions.size()); ++v) {
        d.position =
            std::max(d.position, double(glm::distance(g.positions[v], cpu.positions[v])) / scale);
        d.normal = std::max(d.normal, double(glm::distance(g.normals[v], cpu.normals[v])));
    }
    return d;
}

Scene load_character(const std::string& name) {
    if (name == "synthetic") return testing::make_character();
    if (name == "synthetic_skins")  // each mesh its own skin, disagreeing on the bind pose
        return testing::make_character_with_disagreeing_skins(
            glm::translate(glm::mat4(1.0f), glm::vec3(0.01f, 0.03f, -0.02f)));
    Scene scene;
    std::string error;
    EXPECT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/" + name, &scene, &error)) << error;
    return scene;
}

class GpuDeformer : public ::testing::TestWithParam<const char*> {
  protected:
    void SetUp() override { SWEEPSKIN_SKIP_WITHOUT_GL(); }
};

// Both backends, frame by frame, in every mode the character has.
TEST_P(GpuDeformer, MatchesTheCpuBackend) {
    const Scene scene = load_character(GetParam());
    SweepAsset asset;
    baker::BakeReport report;
    std::string error;
    const bool baked = baker::bake(scene, {}, &asset, &report, &error);

    // Plain glTF skinning from the Scene alone.
    const SweepAsset plain = scene_asset(scene);
    gpu::ComputeDeformer skinning;
    ASSERT_TRUE(gpu::ComputeDeformer::create(scene, &skinning, &error)) << error;
    const float height = baked ? asset.height : bind_height(scene);
    const std::vector<ScenePose> poses = test_poses(scene, baked ? &asset : nullptr);
    Difference lbs, dqs;
    for (const ScenePose& pose : poses) {
        ASSERT_TRUE(gpu_update(skinning, plain, nullptr, pose, Deformer::lbs));
        lbs.include(compare(cpu_frame(plain, nullptr, pose, Deformer::lbs), skinning, height));
        ASSERT_TRUE(gpu_update(skinning, plain, nullptr, pose, Deformer::dqs));
        dqs.include(compare(cpu_frame(plain, nullptr, pose, Deformer::dqs), skinning, height));
    }
    std::printf(
        "%s: %zu vertices, %zu poses; max |gpu - cpu| lbs %.3g / %.3g, dqs %.3g / %.3g "
        "(positions of height / normals)\n",
        GetParam(), vertex_count(scene), poses.size(), lbs.position, lbs.normal, dqs.position,
        dqs.normal);
    for (const Difference& d : {lbs, dqs}) {
        EXPECT_LE(d.position, kPositionTolerance);
        EXPECT_LE(d.normal, kNormalTolerance);
    }
    if (!baked) {
        std::printf("%s: not baked (%s), so skinning only\n", GetParam(), error.c_str());
        return;
    }

    // The baked character: both skinnings and the sweep, plain and with every shape control.
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, rig, &deformer, &error)) << error;
    Difference asset_lbs, asset_dqs, sweep, controlled;
    for (const ScenePose& pose : poses) {
        Character c = character_in(asset, &rig, pose, Deformer::lbs);
        const SweepStatePtr frame = make_sweep_state(asset);
        c.shape.keep_volume = false;
        ASSERT_TRUE(deformer.update(c, nullptr));
        asset_lbs.include(compare(testing::deform_on_cpu(c, nullptr), deformer, height));
        c.deformer = Deformer::dqs;
        ASSERT_TRUE(deformer.update(c, nullptr));
        asset_dqs.include(compare(testing::deform_on_cpu(c, nullptr), deformer, height));
        c.deformer = Deformer::sweep;
        update_sweep(asset, rig, c.pose, c.shape, *frame);
        ASSERT_TRUE(deformer.update(c, frame.get()));
        sweep.include(compare(testing::deform_on_cpu(c, frame.get()), deformer, height));

        c.shape.keep_volume = true;
        for (size_t l = 0; l < c.shape.controls.size(); ++l)
            c.shape.controls[l] = {1.1f + 0.05f * float(l), 1.0f, 0.9f, 0.3f};
        update_sweep(asset, rig, c.pose, c.shape, *frame);
        ASSERT_TRUE(deformer.update(c, frame.get()));
        controlled.include(compare(testing::deform_on_cpu(c, frame.get()), deformer, height));
    }
    std::printf(
        "%s: %zu limb vertices; asset lbs %.3g / %.3g, asset dqs %.3g / %.3g, sweep %.3g / %.3g, "
        "controls + volume %.3g / %.3g (positions of height / normals)\n",
        GetParam(), report.limb_vertices, asset_lbs.position, asset_lbs.normal, asset_dqs.position,
        asset_dqs.normal, sweep.position, sweep.normal, controlled.position, controlled.normal);
    for (const Difference& d : {asset_lbs, asset_dqs, sweep, controlled}) {
        EXPECT_LE(d.position, kPositionTolerance);
        EXPECT_LE(d.normal, kNormalTolerance);
    }
}

INSTANTIATE_TEST_SUITE_P(Characters, GpuDeformer,
                         ::testing::Values("synthetic", "synthetic_skins", "mannequiny.glb",
                                           "quaternius_men_casual.glb", "CesiumMan.glb",
                                           "RobotExpressive.glb", "RiggedFigure.glb",
                                           "RiggedSimple.glb", "SimpleSkin.gltf",
                                           "kenney_character.glb"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                             const std::string name = param.param;
                             return name.substr(0, name.find('.'));
                         });

// Poses that do not belong to the deformer's scene are refused, and nothing is dispatched.
TEST(GpuDeformerContract, RejectsPosesOfAnotherScene) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    const Scene scene = testing::make_character();
    SweepAsset asset;
    baker::BakeReport report;
    std::string error;
    ASSERT_TRUE(baker::bake(scene, {}, &asset, &report, &error)) << error;
    const std::shared_ptr<SweepRig> rig = testing::rig_of(asset);
    gpu::ComputeDeformer skinning, deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(scene, &skinning, &error)) << error;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, *rig, &deformer, &error)) << error;
    Character c;
    ASSERT_TRUE(make_character(asset, rig, Deformer::sweep, &c, &error)) << error;
    SweepStatePtr frame = make_sweep_state(asset);
    ASSERT_TRUE(update_character(c, frame.get()));
    EXPECT_FALSE(skinning.update(c, frame.get()));  // made without a rig
    EXPECT_FALSE(deformer.update(c, nullptr));      // the sweep without its frame
    EXPECT_TRUE(deformer.update(c, frame.get()));
    frame->limbs.pop_back();
    EXPECT_FALSE(deformer.update(c, frame.get()));
    // Dual quaternion skinning needs the pose's dual quaternions kept current.
    c.deformer = Deformer::dqs;
    EXPECT_FALSE(deformer.update(c, nullptr));
    ASSERT_TRUE(update_character(c, nullptr));
    EXPECT_TRUE(deformer.update(c, nullptr));
    c.pose.models.pop_back();
    c.deformer = Deformer::lbs;
    EXPECT_FALSE(deformer.update(c, nullptr));
    EXPECT_EQ(deformer.vertex_count(), vertex_count(scene));
    EXPECT_EQ(deformer.first_vertex(0, 0), 0u);
}

// A forearm turned 200 degrees has its dual quaternion in the other hemisphere from the upper
// arm's, so the elbow's vertices blend only after the kernel flips one of them, as the CPU does.
TEST(GpuDeformerContract, DualQuaternionsBlendAcrossHemispheres) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    const Scene scene = testing::make_character();
    std::string error;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(scene, &deformer, &error)) << error;
    const SweepAsset plain = scene_asset(scene);
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    pose.dual_quaternions = true;
    const int32_t upper = scene.skeleton.find("upperarm.l"),
                  lower = scene.skeleton.find("lowerarm.l");
    rotate(pose, lower, glm::vec3(0, 0, 1), 200.0f);
    update_matrices(scene, pose);
    const std::vector<int32_t>& joints = scene.skins[0].joints;
    const auto joint = [&](int32_t node) {
        return size_t(std::find(joints.begin(), joints.end(), node) - joints.begin());
    };
    ASSERT_LT(glm::dot(pose.skin_dual_quaternions[joint(upper)].real,
                       pose.skin_dual_quaternions[joint(lower)].real),
              0.0f);
    ASSERT_TRUE(gpu_update(deformer, plain, nullptr, pose, Deformer::dqs));
    const Frame cpu = cpu_frame(plain, nullptr, pose, Deformer::dqs);
    const Difference d = compare(cpu, deformer, bind_height(scene));
    EXPECT_LE(d.position, kPositionTolerance);
    EXPECT_LE(d.normal, kNormalTolerance);
}

// `scene` baked with the default options into `asset`, or false with a test failure.
bool bake(const Scene& scene, SweepAsset* asset) {
    baker::BakeReport report;
    std::string error;
    const bool baked = baker::bake(scene, {}, asset, &report, &error);
    EXPECT_TRUE(baked) << error;
    return baked;
}

// Editing a limb's detail (set_detail) changes its detail weights; update_detail re-evaluates its
// lattices on the GPU, which then draws what the CPU does, with shape controls that scale the
// ellipse and keep the detail (SectionTransform::detail) and with all detail off (the base sweep).
TEST(GpuDeformerContract, FollowsEditedDetail) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    const Scene scene = load_character("mannequiny.glb");
    SweepAsset asset;
    ASSERT_TRUE(bake(scene, &asset));
    std::string error;
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    SweepRig& rig = *shared_rig;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, rig, &deformer, &error)) << error;
    Character c = character_in(asset, &rig, test_poses(scene, &asset).back(), Deformer::sweep);
    const SweepStatePtr frame = make_sweep_state(asset);
    c.shape.controls[0] = {1.2f, 1.1f, 0.9f, 0.3f};
    update_sweep(asset, rig, c.pose, c.shape, *frame);
    const Frame before = testing::deform_on_cpu(c, frame.get());
    for (const float residual : {1.0f, 0.0f}) {
        const std::vector<float> weights = {1.0f, 0.5f, residual};
        ASSERT_TRUE(set_detail(asset, rig, 0, weights, residual, &error)) << error;
        ASSERT_TRUE(deformer.update_detail(asset, rig, 0, &error)) << error;
        update_sweep(asset, rig, c.pose, c.shape, *frame);
        ASSERT_TRUE(deformer.update(c, frame.get()));
        const Frame cpu = testing::deform_on_cpu(c, frame.get());
        EXPECT_NE(cpu.positions, before.positions);
        const Difference d = compare(cpu, deformer, asset.height);
        EXPECT_LE(d.position, kPositionTolerance);
        EXPECT_LE(d.normal, kNormalTolerance);
    }
    SweepAsset other = asset;
    other.limbs[0].layers.pop_back();
    EXPECT_FALSE(deformer.update_detail(other, rig, 0, &error));
    EXPECT_FALSE(deformer.update_detail(asset, rig, asset.limbs.size(), &error));
}

// The GPU evaluates the lattices itself (OpenSubdiv's GL compute evaluator), not the CPU rig's
// cache: one control value of an asset's finest level changed after the deformer was made, and
// only update_detail told, moves the vertices in its support as a rig made from the edited asset
// does on the CPU, while the CPU rig the deformer was made from stays as it was.
TEST(GpuDeformerContract, EvaluatesTheLatticesItself) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    const Scene scene = load_character("mannequiny.glb");
    SweepAsset asset;
    ASSERT_TRUE(bake(scene, &asset));
    std::string error;
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, rig, &deformer, &error)) << error;
    const ScenePose pose = test_poses(scene, &asset).back();
    const SweepStatePtr frame = make_sweep_state(asset);
    Character c = character_in(asset, &rig, pose, Deformer::sweep);
    update_sweep(asset, rig, c.pose, c.shape, *frame);
    const Frame before = testing::deform_on_cpu(c, frame.get());

    SweepAsset edited = asset;
    // The control value nearest the limb's first vertex, which its basis weighs most there.
    const LimbVertex& vertex = asset.limbs[0].vertices[0];
    Lattice& finest = edited.limbs[0].layers[vertex.layer].levels.back();
    const LatticeCoordinate at = locate(finest, vertex.u, vertex.v);
    finest.at(at.row + 1 + (at.t > 0.5f), (at.column + (at.s > 0.5f)) % finest.columns) +=
        0.01f * asset.height;
    const std::shared_ptr<SweepRig> edited_rig = testing::rig_of(edited);
    Character e = character_in(edited, edited_rig.get(), pose, Deformer::sweep);
    update_sweep(edited, *edited_rig, e.pose, e.shape, *frame);
    ASSERT_TRUE(deformer.update_detail(edited, rig, 0, &error)) << error;
    ASSERT_TRUE(deformer.update(c, frame.get()));
    const Frame cpu = testing::deform_on_cpu(e, frame.get());
    size_t moved = 0;
    for (size_t v = 0; v < cpu.positions.size(); ++v)
        moved += glm::distance(cpu.positions[v], before.positions[v]) > 1e-3f * asset.height;
    EXPECT_GT(moved, 0u);  // the finest level is sparse: a control value's support holds few
    const Difference d = compare(cpu, deformer, asset.height);
    EXPECT_LE(d.position, kPositionTolerance);
    EXPECT_LE(d.normal, kNormalTolerance);
}

// Tangents: a deformer made with DeformerOptions::tangents against deform_with_tangents, whose
// interleaved layout (stride 40: position, normal, tangent) is the GPU's.

struct TangentDifference {
    double xyz = 0;       // largest |gpu - cpu| of the tangents' xyz
    size_t w_differ = 0;  // vertices whose w differs
    // Of the GPU's tangents where the CPU's is not zero: the largest | |t| - 1 | and |t . n|
    // with the GPU's own normal.
    double unit = 0, perpendicular = 0;

    void include(const TangentDifference& d) {
        xyz = std::max(xyz, d.xyz), w_differ += d.w_differ;
        unit = std::max(unit, d.unit), perpendicular = std::max(perpendicular, d.perpendicular);
    }
    void expect_match() const {
        EXPECT_LE(xyz, kNormalTolerance);
        EXPECT_EQ(w_differ, 0u);
        EXPECT_LE(unit, 1e-5);
        EXPECT_LE(perpendicular, kNormalTolerance);
    }
};

TangentDifference compare_tangents(const Frame& cpu, const gpu::ComputeDeformer& deformer) {
    Frame g;
    EXPECT_TRUE(deformer.read_back(&g.positions, &g.normals, &g.tangents));
    EXPECT_EQ(g.tangents.size(), cpu.tangents.size());
    TangentDifference d;
    for (size_t v = 0; v < std::min(g.tangents.size(), cpu.tangents.size()); ++v) {
        const glm::vec4 t = g.tangents[v], c = cpu.tangents[v];
        d.xyz = std::max(d.xyz, double(glm::distance(glm::vec3(t), glm::vec3(c))));
        d.w_differ += t.w != c.w;
        if (c == glm::vec4(0.0f)) continue;  // a primitive without tangents
        d.unit = std::max(d.unit, double(std::abs(glm::length(glm::vec3(t)) - 1.0f)));
        d.perpendicular =
            std::max(d.perpendicular, double(std::abs(glm::dot(glm::vec3(t), g.normals[v]))));
    }
    return d;
}

// How many vertices' tangents differ between two frames by more than `by`.
size_t tangents_apart(const Frame& a, const Frame& b, float by) {
    size_t apart = 0;
    for (size_t v = 0; v < a.tangents.size(); ++v)
        apart += glm::distance(glm::vec3(a.tangents[v]), glm::vec3(b.tangents[v])) > by;
    return apart;
}

// The GPU's tangents of an instance's primitive that has none are zero, as the header says.
void expect_zero_tangents(const gpu::ComputeDeformer& deformer, const Scene& scene, size_t instance,
                          size_t primitive) {
    Frame g;
    ASSERT_TRUE(deformer.read_back(&g.positions, &g.normals, &g.tangents));
    const Primitive& prim = scene.meshes[scene.instances[instance].mesh].primitives[primitive];
    ASSERT_TRUE(prim.tangents.empty());
    for (size_t v = 0; v < prim.positions.size(); ++v)
        EXPECT_EQ(g.tangents[deformer.first_vertex(instance, primitive) + v], glm::vec4(0.0f));
}

// mannequiny baked with tangents from its UVs (the rig made after them: it binds them), and a
// deformer that writes them.
class GpuDeformerTangents : public ::testing::Test {
  protected:
    void SetUp() override {
        SWEEPSKIN_SKIP_WITHOUT_GL();
        ASSERT_TRUE(bake(load_character("mannequiny.glb"), &asset_));
        testing::add_uv_tangents(asset_);
        rig_ = testing::rig_of(asset_);
        std::string error;
        ASSERT_TRUE(gpu::ComputeDeformer::create(asset_, *rig_, &deformer_, &error, {true}))
            << error;
    }

    SweepAsset asset_;
    std::shared_ptr<SweepRig> rig_;
    gpu::ComputeDeformer deformer_;
};

// Every mode through the test poses (clip frames, bent and twisted limbs) and the sweep's shape
// controls: the GPU's tangents are the CPU's, and its positions and normals too.
TEST_F(GpuDeformerTangents, MatchTheCpuBackend) {
    EXPECT_EQ(deformer_.output_stride(), gpu::kTangentOutputStride);
    EXPECT_EQ(deformer_.tangent_offset(), gpu::kTangentOffset);
    const SweepStatePtr frame = make_sweep_state(asset_);
    TangentDifference lbs, dqs, sweep, controlled;
    for (const ScenePose& pose : test_poses(asset_.scene, &asset_)) {
        Character c = character_in(asset_, rig_.get(), pose, Deformer::lbs);
        c.shape.keep_volume = false;
        const auto check = [&](const SweepState* state, TangentDifference* d) {
            ASSERT_TRUE(deformer_.update(c, state));
            const Frame cpu = testing::deform_with_tangents(c, state);
            d->include(compare_tangents(cpu, deformer_));
            const Difference rest = compare(cpu, deformer_, asset_.height);
            EXPECT_LE(rest.position, kPositionTolerance);
            EXPECT_LE(rest.normal, kNormalTolerance);
        };
        check(nullptr, &lbs);
        c.deformer = Deformer::dqs;
        check(nullptr, &dqs);
        c.deformer = Deformer::sweep;
        update_sweep(asset_, *rig_, c.pose, c.shape, *frame);
        check(frame.get(), &sweep);
        c.shape.keep_volume = true;
        for (size_t l = 0; l < c.shape.controls.size(); ++l)
            c.shape.controls[l] = {1.1f + 0.05f * float(l), 1.0f, 0.9f, 0.3f};
        update_sweep(asset_, *rig_, c.pose, c.shape, *frame);
        check(frame.get(), &controlled);
    }
    std::printf(
        "mannequiny tangents: max |gpu - cpu| lbs %.3g, dqs %.3g, sweep %.3g, controls + volume "
        "%.3g; largest | |t| - 1 | %.3g, |t . n| %.3g\n",
        lbs.xyz, dqs.xyz, sweep.xyz, controlled.xyz,
        std::max({lbs.unit, dqs.unit, sweep.unit, controlled.unit}),
        std::max(
            {lbs.perpendicular, dqs.perpendicular, sweep.perpendicular, controlled.perpendicular}));
    for (const TangentDifference& d : {lbs, dqs, sweep, controlled}) d.expect_match();
}

// The tangents come from the rest tangents through each kernel, not through another: on a limb
// bent and twisted, the sweep's differ from skinning's and both from the bind pose's, and the
// GPU's are still the CPU's.
TEST_F(GpuDeformerTangents, FollowEachDeformer) {
    ScenePose pose = make_pose(asset_.scene);
    set_bind_pose_per_skin(asset_.scene, pose);
    update_matrices(asset_.scene, pose);
    const Frame bind = testing::deform_with_tangents(
        character_in(asset_, rig_.get(), pose, Deformer::lbs), nullptr);
    const Limb& limb = asset_.limbs[0];
    rotate(pose, limb.joints[1], glm::vec3(1, 0, 0), 90.0f);
    rotate(pose, limb.joints[2], glm::vec3(0, 1, 0), 60.0f);
    update_matrices(asset_.scene, pose);
    Character c = character_in(asset_, rig_.get(), pose, Deformer::lbs);
    const Frame skinned = testing::deform_with_tangents(c, nullptr);
    ASSERT_TRUE(deformer_.update(c, nullptr));
    compare_tangents(skinned, deformer_).expect_match();
    c.deformer = Deformer::sweep;
    const SweepStatePtr frame = make_sweep_state(asset_);
    update_sweep(asset_, *rig_, c.pose, c.shape, *frame);
    const Frame swept = testing::deform_with_tangents(c, frame.get());
    ASSERT_TRUE(deformer_.update(c, frame.get()));
    compare_tangents(swept, deformer_).expect_match();
    const size_t limb_vertices = limb.vertices.size();
    EXPECT_GT(tangents_apart(skinned, bind, 0.1f), limb_vertices / 4);
    EXPECT_GT(tangents_apart(swept, skinned, 0.01f), limb_vertices / 4);
}

// Without the option the output keeps its 24-byte record, which has no tangents to read back,
// though the character has tangents.
TEST_F(GpuDeformerTangents, AreOnlyWrittenWhenAskedFor) {
    std::string error;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset_, *rig_, &deformer, &error)) << error;
    EXPECT_EQ(deformer.output_stride(), gpu::kOutputStride);
    EXPECT_EQ(deformer.tangent_offset(), kNoAttribute);
    const SweepStatePtr frame = make_sweep_state(asset_);
    Character c =
        character_in(asset_, rig_.get(), test_poses(asset_.scene, &asset_).back(), Deformer::sweep);
    update_sweep(asset_, *rig_, c.pose, c.shape, *frame);
    ASSERT_TRUE(deformer.update(c, frame.get()));
    const Difference d = compare(testing::deform_on_cpu(c, frame.get()), deformer, asset_.height);
    EXPECT_LE(d.position, kPositionTolerance);
    EXPECT_LE(d.normal, kNormalTolerance);
    Frame g;
    EXPECT_FALSE(deformer.read_back(&g.positions, &g.normals, &g.tangents));
}

// Morph targets' tangent deltas, on RobotExpressive, which has neither UVs nor tangents: every
// primitive but the first with morph targets gets tangents from planar UVs and every other target
// of those tangent deltas. Through clip frames and morph weights the GPU's tangents are the
// CPU's, and the primitive without tangents gets zero ones.
TEST(GpuDeformerMorphedTangents, MatchTheCpuBackend) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    SweepAsset asset = scene_asset(load_character("RobotExpressive.glb"));
    Scene& scene = asset.scene;
    const Primitive* without = nullptr;
    for (Mesh& mesh : scene.meshes)
        for (Primitive& p : mesh.primitives) {
            if (!without && !p.targets.empty()) {
                without = &p;
                continue;
            }
            p.uvs.clear();
            for (const glm::vec3& position : p.positions)
                p.uvs.emplace_back(position.x, position.y);
        }
    ASSERT_NE(without, nullptr);
    testing::add_uv_tangents(asset);
    ASSERT_TRUE(without->tangents.empty());
    for (Mesh& mesh : scene.meshes)
        for (Primitive& p : mesh.primitives)
            for (size_t t = 0; t < p.targets.size() && !p.tangents.empty(); t += 2)
                for (size_t v = 0; v < p.positions.size(); ++v)
                    p.targets[t].tangents.push_back(
                        0.5f * glm::cross(p.normals[v], glm::vec3(p.tangents[v])));
    std::string error;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(scene, &deformer, &error, {true})) << error;
    const std::vector<ScenePose> poses = test_poses(scene, nullptr);
    ASSERT_TRUE(std::any_of(poses.back().weights.begin(), poses.back().weights.end(),
                            [](float w) { return w != 0.0f; }));
    TangentDifference lbs, dqs;
    for (const ScenePose& pose : poses)
        for (const Deformer mode : {Deformer::lbs, Deformer::dqs}) {
            const Character c = character_in(asset, nullptr, pose, mode);
            ASSERT_TRUE(deformer.update(c, nullptr));
            const Frame cpu = testing::deform_with_tangents(c, nullptr);
            (mode == Deformer::lbs ? lbs : dqs).include(compare_tangents(cpu, deformer));
        }
    std::printf("RobotExpressive tangents, morphed: max |gpu - cpu| lbs %.3g, dqs %.3g\n", lbs.xyz,
                dqs.xyz);
    lbs.expect_match();
    dqs.expect_match();
    for (size_t i = 0; i < scene.instances.size(); ++i)
        for (size_t p = 0; p < scene.meshes[scene.instances[i].mesh].primitives.size(); ++p)
            if (&scene.meshes[scene.instances[i].mesh].primitives[p] == without)
                expect_zero_tangents(deformer, scene, i, p);
}

// A primitive without tangents on the sweep: its swept and seam vertices get zero tangents too,
// and the others what the CPU gives them.
TEST(GpuDeformerTangentsWithout, SweptPrimitive) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    SweepAsset asset;
    ASSERT_TRUE(bake(load_character("mannequiny.glb"), &asset));
    testing::add_uv_tangents(asset);
    const std::shared_ptr<SweepRig> bound = testing::rig_of(asset);
    const auto swept = std::find_if(
        bound->primitives.begin(), bound->primitives.end(),
        [](const SweepRig::Binding& b) { return b.swept_count > 0 && b.seam_count > 0; });
    ASSERT_NE(swept, bound->primitives.end());
    const size_t primitive = size_t(swept - bound->primitives.begin());  // of instance 0
    ASSERT_LT(primitive, asset.scene.meshes[asset.scene.instances[0].mesh].primitives.size());
    asset.scene.meshes[asset.scene.instances[0].mesh].primitives[primitive].tangents.clear();
    const std::shared_ptr<SweepRig> rig = testing::rig_of(asset);
    std::string error;
    gpu::ComputeDeformer deformer;
    ASSERT_TRUE(gpu::ComputeDeformer::create(asset, *rig, &deformer, &error, {true})) << error;
    Character c =
        character_in(asset, rig.get(), test_poses(asset.scene, &asset).back(), Deformer::sweep);
    const SweepStatePtr frame = make_sweep_state(asset);
    update_sweep(asset, *rig, c.pose, c.shape, *frame);
    ASSERT_TRUE(deformer.update(c, frame.get()));
    compare_tangents(testing::deform_with_tangents(c, frame.get()), deformer).expect_match();
    expect_zero_tangents(deformer, asset.scene, 0, primitive);
}

// A rig made before the asset had tangents binds none: a deformer that writes tangents refuses
// it, as the CPU's SweepJob does, and one that does not takes it.
TEST(GpuDeformerTangentsWithout, RigOfTheAssetBeforeThem) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    SweepAsset asset;
    ASSERT_TRUE(bake(load_character("mannequiny.glb"), &asset));
    const std::shared_ptr<SweepRig> rig = testing::rig_of(asset);
    testing::add_uv_tangents(asset);
    std::string error;
    gpu::ComputeDeformer deformer;
    EXPECT_FALSE(gpu::ComputeDeformer::create(asset, *rig, &deformer, &error, {true}));
    EXPECT_NE(error.find("without the tangents"), std::string::npos) << error;
    EXPECT_TRUE(gpu::ComputeDeformer::create(asset, *rig, &deformer, &error)) << error;
}

}  // namespace
}  // namespace sweepskin
