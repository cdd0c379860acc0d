#include "cpu_frame.h"

#include <gtest/gtest.h>

#include <string>

#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin::testing {

Character character_in(const SweepAsset& asset, const SweepRig* rig, const ScenePose& pose,
                       Deformer deformer) {
    Character c;
    c.asset = &asset;
    c.rig = std::shared_ptr<const SweepRig>(std::shared_ptr<const SweepRig>(), rig);
    c.deformer = deformer;
    c.pose = pose;
    c.shape = make_sweep_shape(asset);
    return c;
}

Vertices deform_on_cpu(const Character& character, const SweepState* frame) {
    const size_t n = vertex_count(character.asset->scene);
    std::vector<glm::vec3> both(2 * n);
    EXPECT_TRUE(deform_character(character, frame, planar_layout(character.asset->scene),
                                 both.data(), both.size() * sizeof(glm::vec3)));
    return {std::vector<glm::vec3>(both.begin(), both.begin() + ptrdiff_t(n)),
            std::vector<glm::vec3>(both.begin() + ptrdiff_t(n), both.end())};
}

std::shared_ptr<SweepRig> rig_of(const SweepAsset& asset) {
    std::string error;
    std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    EXPECT_TRUE(rig) << error;
    return rig ? rig : std::make_shared<SweepRig>();
}

}  // namespace sweepskin::testing
