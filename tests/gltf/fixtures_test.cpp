// The real characters in tests/data: expected counts (as `sweepskin inspect` reports them),
// finite clip samples, and posing through the bind pose and the clips.
#include <cctype>
#include <cmath>
#include <map>
#include <numeric>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "gltf_builder.h"

namespace sweepskin::test {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

struct Fixture {
    const char* file;
    size_t nodes;
    size_t instances;
    size_t vertices;  // over all instances
    std::vector<size_t> skin_joints;
    size_t clips;
};

const Fixture kFixtures[] = {
    {"mannequiny.glb", 47, 1, 10366, {45}, 11},
    {"RobotExpressive.glb", 84, 19, 7214, {43, 43, 43, 43}, 14},
    {"CesiumMan.glb", 22, 1, 3273, {19}, 1},
    {"RiggedFigure.glb", 22, 1, 370, {19}, 1},
    {"RiggedSimple.glb", 5, 1, 96, {2}, 1},
    {"kenney_character.glb", 8, 6, 1038, {}, 4},
    {"quaternius_men_casual.glb", 68, 4, 12516, {49, 49, 49, 49}, 0},
};

// Each file is loaded once for all the tests that read it.
const LoadResult& load_fixture(const std::string& file) {
    static std::map<std::string, LoadResult> loaded;
    auto it = loaded.find(file);
    if (it == loaded.end())
        it = loaded.emplace(file, load_path(std::filesystem::path(SWEEPSKIN_TEST_DATA) / file))
                 .first;
    return it->second;
}

class RealFixture : public testing::TestWithParam<Fixture> {
  protected:
    void SetUp() override {
        loaded_ = &load_fixture(GetParam().file);
        ASSERT_TRUE(loaded_->ok) << loaded_->error;
    }
    const Scene& scene() const { return loaded_->scene; }

    // Every instance's primitives deformed under `pose`, concatenated.
    std::vector<glm::vec3> deform_all(const ScenePose& pose) const {
        std::vector<glm::vec3> all;
        for (size_t i = 0; i < scene().instances.size(); ++i)
            for (size_t p = 0; p < scene().meshes[scene().instances[i].mesh].primitives.size();
                 ++p) {
                const Deformed d = deform(scene(), pose, i, p);
                all.insert(all.end(), d.positions.begin(), d.positions.end());
            }
        return all;
    }

    const LoadResult* loaded_ = nullptr;
};

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

TEST_P(RealFixture, HasTheExpectedCounts) {
    const Fixture& f = GetParam();
    EXPECT_EQ(scene().skeleton.size(), f.nodes);
    EXPECT_TRUE(scene().skeleton.valid());
    EXPECT_EQ(scene().instances.size(), f.instances);
    size_t vertices = 0;
    for (const MeshInstance& inst : scene().instances)
        for (const Primitive& p : scene().meshes[inst.mesh].primitives) {
            vertices += p.positions.size();
            EXPECT_EQ(p.normals.size(), p.positions.size());
            EXPECT_EQ(p.indices.size() % 3, 0u);
        }
    EXPECT_EQ(vertices, f.vertices);
    std::vector<size_t> joints;
    for (const Skin& skin : scene().skins) joints.push_back(skin.joints.size());
    EXPECT_EQ(joints, f.skin_joints);
    EXPECT_EQ(scene().clips.size(), f.clips);
}

TEST_P(RealFixture, SkinWeightsAreNormalized) {
    for (const Mesh& mesh : scene().meshes)
        for (const Primitive& p : mesh.primitives)
            for (size_t v = 0; v < p.positions.size() && p.influences; ++v) {
                const auto first = p.weights.begin() + long(v * p.influences);
                EXPECT_NEAR(std::accumulate(first, first + p.influences, 0.0f), 1.0f, 1e-5f);
            }
}

TEST_P(RealFixture, EveryClipSamplesToFiniteValues) {
    for (const Clip& clip : scene().clips) {
        SCOPED_TRACE(clip.name);
        EXPECT_TRUE(std::isfinite(clip.start) && std::isfinite(clip.duration));
        EXPECT_GE(clip.duration, 0.0f);
        for (int step = -1; step <= 9; ++step) {
            std::vector<Transform> locals = scene().skeleton.rest;
            std::vector<float> weights = scene().rest_weights;
            sample(clip, clip.start + clip.duration * float(step) / 8.0f, locals, weights);
            for (const Transform& t : locals) {
                ASSERT_TRUE(finite(t.translation) && finite(t.scale));
                ASSERT_NEAR(glm::length(t.rotation), 1.0f, 1e-5f);
            }
            for (const float w : weights) ASSERT_TRUE(std::isfinite(w));
        }
    }
}

// Each skin at its own bind (quaternius' four skins disagree by up to 6.6e-5 of their size, so one
// shared skeleton would move its meshes by that much): every skinned vertex where the mesh stores
// it, up to float rounding.
TEST_P(RealFixture, BindPoseLeavesSkinnedVerticesWhereTheMeshStoresThem) {
    ScenePose pose = make_pose(scene());
    set_bind_pose_per_skin(scene(), pose);
    for (size_t i = 0; i < scene().instances.size(); ++i) {
        const MeshInstance& inst = scene().instances[i];
        if (inst.skin < 0) continue;
        for (size_t p = 0; p < scene().meshes[inst.mesh].primitives.size(); ++p) {
            const Primitive& prim = scene().meshes[inst.mesh].primitives[p];
            const Deformed d = deform(scene(), pose, i, p);
            for (size_t v = 0; v < prim.positions.size(); ++v) {
                const float size = std::max(1.0f, glm::length(prim.positions[v]));
                ASSERT_LE(glm::length(d.positions[v] - prim.positions[v]), 1e-5f * size)
                    << "instance " << i << " primitive " << p << " vertex " << v;
            }
        }
    }
}

TEST_P(RealFixture, ClipsPoseTheCharacter) {
    ScenePose pose = make_pose(scene());
    update_matrices(scene(), pose);
    const std::vector<glm::vec3> rest = deform_all(pose);
    for (const glm::vec3& p : rest) ASSERT_TRUE(finite(p));
    bool moved = scene().clips.empty();
    for (const Clip& clip : scene().clips) {
        set_rest_pose(scene(), pose);
        sample(clip, clip.start + 0.5f * clip.duration, pose.locals, pose.weights);
        update_matrices(scene(), pose);
        const std::vector<glm::vec3> posed = deform_all(pose);
        ASSERT_EQ(posed.size(), rest.size());
        for (size_t v = 0; v < posed.size(); ++v) {
            ASSERT_TRUE(finite(posed[v])) << clip.name << " vertex " << v;
            moved = moved || glm::length(posed[v] - rest[v]) > 1e-4f;
        }
    }
    EXPECT_TRUE(moved) << "no clip moves any vertex";
}

INSTANTIATE_TEST_SUITE_P(Data, RealFixture, testing::ValuesIn(kFixtures),
                         [](const testing::TestParamInfo<Fixture>& param_info) {
                             std::string name = param_info.param.file;
                             name = name.substr(0, name.find('.'));
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

TEST(RealFixtures, CesiumManReportsItsRenormalizedVertices) {
    const LoadResult& r = load_fixture("CesiumMan.glb");
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_THAT(r.warnings, Contains(HasSubstr("renormalized skin weights of 210 vertices")));
}

}  // namespace
}  // namespace sweepskin::test
