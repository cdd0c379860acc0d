// Bind poses of characters whose skins disagree (runtime/src/scene.cpp), on the synthetic
// character with a hat skin of arbitrary matrices listed first and a sleeve modelled moved.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "sweepskin/scene.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

const glm::mat4 kSleeveOffset = glm::rotate(
    glm::translate(glm::mat4(1.0f), glm::vec3(0.01f, 0.03f, -0.02f)), 0.05f, glm::vec3(0, 0, 1));

// Every instance's positions under `pose`, one list per instance.
std::vector<std::vector<glm::vec3>> deform_instances(const Scene& scene, const ScenePose& pose) {
    std::vector<std::vector<glm::vec3>> out;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const Primitive& prim = scene.meshes[scene.instances[i].mesh].primitives[0];
        std::vector<glm::vec3> positions(prim.positions.size()), normals(positions.size());
        EXPECT_TRUE(deform_primitive(scene, pose, i, 0, {&positions[0].x}, {&normals[0].x}));
        out.push_back(positions);
    }
    return out;
}

float largest_distance(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
    float worst = 0.0f;
    for (size_t v = 0; v < a.size(); ++v) worst = std::max(worst, glm::distance(a[v], b[v]));
    return worst;
}

// The hat's skin comes first and carries the identity for every joint but the spine: placing
// joints by the first skin that lists them put the legs and arms at the origin. The body skin
// weights the most, so its matrices place the skeleton, and the sleeve lands on the body's arm.
TEST(SceneBindPose, TheSkinThatWeightsTheJointsPlacesThem) {
    const Scene scene = testing::make_character_with_disagreeing_skins(kSleeveOffset);
    const Scene plain = testing::make_character();
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    for (size_t n = 0; n < scene.skeleton.size(); ++n)
        EXPECT_LT(glm::distance(glm::vec3(pose.models[n][3]),
                                glm::vec3(glm::inverse(plain.skins[0].inverse_binds[n])[3])),
                  1e-6f)
            << scene.skeleton.names[n];
    const auto posed = deform_instances(scene, pose);
    EXPECT_LT(largest_distance(posed[1], scene.meshes[1].primitives[0].positions), 1e-6f);
    // The sleeve at the body's bind: where the body's arm is, its own modelling undone.
    std::vector<glm::vec3> unmoved;
    for (const glm::vec3& p : scene.meshes[2].primitives[0].positions)
        unmoved.push_back(glm::vec3(glm::inverse(kSleeveOffset) * glm::vec4(p, 1.0f)));
    EXPECT_LT(largest_distance(posed[2], unmoved), 1e-6f);
    // The disagreement: how far the sleeve's offset moves the joints its mesh weights.
    const Primitive& sleeve = scene.meshes[2].primitives[0];
    float moved = 0.0f;
    for (size_t k = 0; k < sleeve.joints.size(); ++k)
        if (sleeve.weights[k] > 0.0f) {
            const glm::vec3 joint(pose.models[size_t(scene.skins[2].joints[sleeve.joints[k]])][3]);
            moved = std::max(
                moved, glm::distance(glm::vec3(kSleeveOffset * glm::vec4(joint, 1.0f)), joint));
        }
    EXPECT_GT(moved, 0.03f);
    EXPECT_NEAR(skin_bind_disagreement(scene), moved, 1e-6f);
    EXPECT_EQ(skin_bind_disagreement(plain), 0.0f);
}

// Each skin at its own bind: every mesh exactly as modelled, and a joint turned afterwards turns
// each mesh about its own skeleton's joint (the sleeve moves as the body's arm does, moved by
// its offset). Back at the rest pose the skins share one skeleton again.
TEST(SceneBindPose, EachSkinKeepsItsOwnBind) {
    const Scene scene = testing::make_character_with_disagreeing_skins(kSleeveOffset);
    ScenePose pose = make_pose(scene);
    set_bind_pose_per_skin(scene, pose);
    const auto posed = deform_instances(scene, pose);
    for (size_t i = 0; i < scene.instances.size(); ++i)
        EXPECT_LT(largest_distance(posed[i], scene.meshes[i].primitives[0].positions), 1e-6f) << i;

    const int32_t elbow = scene.skeleton.find("lowerarm.l");
    pose.locals[size_t(elbow)].rotation *= glm::angleAxis(1.2f, glm::vec3(0, 0, 1));
    update_matrices(scene, pose);
    const auto bent = deform_instances(scene, pose);
    const Primitive& body = scene.meshes[1].primitives[0];
    const std::vector<glm::vec3>& sleeve = scene.meshes[2].primitives[0].positions;
    size_t matched = 0;
    for (size_t v = 0; v < body.positions.size(); ++v)
        for (size_t k = 0; k < sleeve.size(); ++k)
            if (glm::distance(glm::vec3(kSleeveOffset * glm::vec4(body.positions[v], 1.0f)),
                              sleeve[k]) < 1e-6f) {
                EXPECT_LT(glm::distance(glm::vec3(kSleeveOffset * glm::vec4(bent[1][v], 1.0f)),
                                        bent[2][k]),
                          1e-5f);
                ++matched;
            }
    EXPECT_EQ(matched, sleeve.size());
    EXPECT_GT(largest_distance(bent[2], sleeve), 0.1f);  // the turn moved it

    set_rest_pose(scene, pose);
    EXPECT_TRUE(pose.skin_models.empty() && pose.skin_bind_corrections.empty());
}

}  // namespace
}  // namespace sweepskin
