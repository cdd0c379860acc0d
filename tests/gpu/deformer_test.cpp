// The GL compute backend against the CPU runtime: every fixture in tests/data and the synthetic
// humanoid, baked, through clip frames, bent and twisted limbs, morph weights and the sweep's
// shape controls, in every mode (linear blend and dual quaternion skinning, the sweep); the GPU
// output must match the CPU output to 1e-5 of the character's height (or of the posed frame's
// extent where that is larger, see compare()). Without an OpenGL 4.3 context every test skips and
// says why.
#include "sweepskin/gpu/deformer.h"

#include <gtest/gtest.h>

#include <algorithm>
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

}  // namespace
}  // namespace sweepskin
