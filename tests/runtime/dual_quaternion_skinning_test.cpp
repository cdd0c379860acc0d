#include "sweepskin/dual_quaternion_skinning.h"

#include <gtest/gtest.h>

#include <random>
#include <thread>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace sweepskin {
namespace {

glm::mat4 rigid(float degrees, const glm::vec3& axis, const glm::vec3& translation) {
    return glm::rotate(glm::translate(glm::mat4(1), translation), glm::radians(degrees),
                       glm::normalize(axis));
}

DualQuaternion convert(const glm::mat4& m) {
    DualQuaternion q;
    EXPECT_TRUE(to_dual_quaternions(Span<const glm::mat4>(&m, 1), Span<DualQuaternion>(&q, 1)));
    return q;
}

// The translation of a unit dual quaternion: 2 * vec(dual * conj(real)).
glm::vec3 translation_of(const DualQuaternion& q) {
    const glm::quat t = 2.0f * q.dual * glm::conjugate(q.real);
    return glm::vec3(t.x, t.y, t.z);
}

float max_difference(const glm::mat3& a, const glm::mat3& b) {
    float d = 0;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
    return d;
}

struct Fixture {
    std::vector<glm::mat4> matrices;
    std::vector<DualQuaternion> joints;
    std::vector<uint16_t> indices;
    std::vector<float> weights;
    std::vector<glm::vec3> positions, normals;
};

// Random rigid joint matrices (or, with `scaled`, rotation * non-uniform scale * shear) and
// random influences summing to 1.
Fixture make_fixture(size_t vertices, uint32_t influences, unsigned seed, bool scaled = false) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    Fixture f;
    for (int j = 0; j < 6; ++j) {
        const glm::vec3 axis = glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 1e-3f);
        glm::mat4 m = rigid(170.0f * u(rng), axis, glm::vec3(u(rng), u(rng), u(rng)));
        if (scaled) {
            glm::mat4 shear(1);
            shear[1][0] = 0.4f * u(rng);
            shear[2][1] = 0.3f * u(rng);
            m = glm::scale(m, glm::vec3(1.0f + 0.5f * u(rng), 1.0f, 1.0f + 0.3f * u(rng))) * shear;
        }
        f.matrices.push_back(m);
    }
    f.joints.resize(f.matrices.size());
    EXPECT_TRUE(to_dual_quaternions(f.matrices, f.joints));
    for (size_t v = 0; v < vertices; ++v) {
        f.positions.push_back(glm::vec3(u(rng), u(rng), u(rng)));
        f.normals.push_back(glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f)));
        float sum = 0;
        for (uint32_t k = 0; k < influences; ++k) {
            f.indices.push_back(static_cast<uint16_t>(rng() % f.joints.size()));
            f.weights.push_back(u(rng) + 1.0f);
            sum += f.weights.back();
        }
        for (uint32_t k = 0; k < influences; ++k) f.weights[v * influences + k] /= sum;
    }
    return f;
}

DualQuaternionSkinningJob make_job(const Fixture& f, uint32_t influences,
                                   std::vector<glm::vec3>& out_p, std::vector<glm::vec3>& out_n) {
    out_p.assign(f.positions.size(), glm::vec3(0));
    out_n.assign(f.positions.size(), glm::vec3(0));
    DualQuaternionSkinningJob job;
    job.joint_dual_quaternions = f.joints;
    job.influences = influences;
    job.joint_indices = f.indices;
    job.joint_weights = f.weights;
    job.vertex_count = f.positions.size();
    job.in_positions = {&f.positions[0].x};
    job.in_normals = {&f.normals[0].x};
    job.out_positions = {&out_p[0].x};
    job.out_normals = {&out_n[0].x};
    return job;
}

TEST(DualQuaternionConversion, RigidMatrixGivesItsRotationAndTranslation) {
    const Fixture f = make_fixture(0, 1, 1);
    for (size_t j = 0; j < f.matrices.size(); ++j) {
        const DualQuaternion& q = f.joints[j];
        EXPECT_NEAR(glm::length(q.real), 1.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(q.real, q.dual), 0.0f, 1e-6f);  // unit dual quaternion
        EXPECT_LT(max_difference(glm::mat3_cast(q.real), glm::mat3(f.matrices[j])), 1e-6f);
        EXPECT_LT(glm::distance(translation_of(q), glm::vec3(f.matrices[j][3])), 1e-6f);
        EXPECT_LT(max_difference(q.scale_shear, glm::mat3(1)), 1e-6f);
    }
}

TEST(DualQuaternionConversion, ScaleAndShearBecomeTheSymmetricPolarFactor) {
    const Fixture f = make_fixture(0, 1, 2, /*scaled=*/true);
    for (size_t j = 0; j < f.matrices.size(); ++j) {
        const DualQuaternion& q = f.joints[j];
        const glm::mat3 r = glm::mat3_cast(q.real), s = q.scale_shear;
        EXPECT_LT(max_difference(r * s, glm::mat3(f.matrices[j])), 1e-5f);
        EXPECT_LT(max_difference(s, glm::transpose(s)), 1e-5f);
        EXPECT_GT(glm::determinant(s), 0.0f);
        EXPECT_LT(glm::distance(translation_of(q), glm::vec3(f.matrices[j][3])), 1e-6f);
    }
    // Without shear the polar factors are the rotation and the scale themselves.
    const glm::mat4 r = rigid(70, glm::vec3(1, 2, 3), glm::vec3(4, 5, 6));
    const DualQuaternion q = convert(glm::scale(r, glm::vec3(2, 0.5f, 3)));
    EXPECT_LT(max_difference(glm::mat3_cast(q.real), glm::mat3(r)), 1e-6f);
    EXPECT_LT(max_difference(q.scale_shear, glm::mat3(glm::scale(glm::mat4(1), {2, 0.5f, 3}))),
              1e-5f);
}

TEST(DualQuaternionConversion, MirrorGoesIntoScaleShear) {
    const glm::mat4 m = glm::scale(rigid(40, glm::vec3(0, 1, 1), glm::vec3(1, 0, 0)), {-1, 2, 1});
    const DualQuaternion q = convert(m);
    EXPECT_LT(max_difference(glm::mat3_cast(q.real) * q.scale_shear, glm::mat3(m)), 1e-5f);
    EXPECT_LT(glm::determinant(q.scale_shear), 0.0f);
}

TEST(DualQuaternionConversion, SingularMatrixKeepsAllOfItInScaleShear) {
    const glm::mat4 m = glm::scale(rigid(40, glm::vec3(0, 1, 1), glm::vec3(1, 2, 3)), {0, 0, 0});
    const DualQuaternion q = convert(m);
    EXPECT_EQ(q.real, glm::quat(1, 0, 0, 0));
    EXPECT_EQ(q.scale_shear, glm::mat3(m));
    EXPECT_EQ(translation_of(q), glm::vec3(1, 2, 3));
}

TEST(DualQuaternionConversion, RejectsTooSmallOutput) {
    const std::vector<glm::mat4> matrices(3, glm::mat4(1));
    std::vector<DualQuaternion> out(2);
    out[0].real = glm::quat(0, 1, 0, 0);
    EXPECT_FALSE(to_dual_quaternions(matrices, out));
    EXPECT_EQ(out[0].real, glm::quat(0, 1, 0, 0));  // untouched
}

// One influence (or several on one joint, or the rigid mode) is that joint's matrix exactly:
// positions M * p, normals the inverse transpose, for rigid, scaled, sheared and mirrored joints.
TEST(DualQuaternionSkinning, SingleInfluenceEqualsTheJointMatrix) {
    for (const bool scaled : {false, true}) {
        Fixture f = make_fixture(200, 1, 3, scaled);
        f.matrices.push_back(
            glm::scale(rigid(30, glm::vec3(1, 1, 0), glm::vec3(0, 1, 0)), {-1, 1, 2}));
        f.joints.push_back(convert(f.matrices.back()));
        for (size_t v = 0; v < f.positions.size(); v += 7) f.indices[v] = 6;  // the mirror
        std::vector<glm::vec3> p, n;
        ASSERT_TRUE(make_job(f, 1, p, n).run());
        for (size_t v = 0; v < f.positions.size(); ++v) {
            const glm::mat4& m = f.matrices[f.indices[v]];
            const glm::vec3 en = glm::normalize(glm::inverseTranspose(glm::mat3(m)) * f.normals[v]);
            EXPECT_LT(glm::distance(p[v], glm::vec3(m * glm::vec4(f.positions[v], 1))), 1e-5f);
            EXPECT_LT(glm::distance(n[v], en), 1e-5f);
        }
        // Four influences on the same joint with weights summing to 1, and the rigid mode.
        Fixture same = f;
        same.indices.assign(4 * f.positions.size(), 2);
        same.weights.assign(4 * f.positions.size(), 0.25f);
        std::vector<glm::vec3> p4, n4;
        ASSERT_TRUE(make_job(same, 4, p4, n4).run());
        DualQuaternionSkinningJob rigid_job = make_job(same, 0, p, n);
        rigid_job.joint_dual_quaternions = Span<const DualQuaternion>(&f.joints[2], 1);
        ASSERT_TRUE(rigid_job.run());
        for (size_t v = 0; v < f.positions.size(); ++v) {
            const glm::vec3 e = glm::vec3(f.matrices[2] * glm::vec4(f.positions[v], 1));
            EXPECT_LT(glm::distance(p4[v], e), 1e-5f);
            EXPECT_LT(glm::distance(p[v], e), 1e-5f);
            EXPECT_LT(glm::distance(n4[v], n[v]), 1e-5f);
        }
    }
}

// The candy-wrapper artifact of LBS that the paper sets out to remove: a forearm twisted half a
// turn about its own axis. Blending the two joints 50/50, LBS averages a point with its mirror
// image and puts it on the axis; DQS rotates it a quarter turn and keeps its distance and a radial
// normal. At weight w LBS leaves it at |1 - 2w| of its distance, DQS at all of it.
TEST(DualQuaternionSkinning, HalfTwistKeepsDistanceFromTheBoneAxisWhereLbsCollapses) {
    // Bone from the shoulder at the origin to the elbow at (1, 0, 0); the posed arm is moved by
    // (0, 2, 3) and the elbow joint twists 180 degrees about the bone (x) axis.
    const glm::mat4 moved = glm::translate(glm::mat4(1), glm::vec3(0, 2, 3));
    const glm::mat4 elbow_bind = glm::translate(glm::mat4(1), glm::vec3(1, 0, 0));
    const std::vector<glm::mat4> matrices = {
        moved, moved * elbow_bind * rigid(180, glm::vec3(1, 0, 0), glm::vec3(0)) *
                   glm::inverse(elbow_bind)};
    std::vector<DualQuaternion> joints(2);
    ASSERT_TRUE(to_dual_quaternions(matrices, joints));
    const glm::vec3 rest(1, 1, 0), rest_normal(0, 1, 0);  // 1 from the axis, normal radial
    const auto distance_from_axis = [](const glm::vec3& p) {
        return glm::length(glm::vec2(p.y - 2, p.z - 3));
    };
    const std::vector<uint16_t> indices = {0, 1};
    for (int step = 0; step <= 10; ++step) {
        const float w = 0.1f * float(step);
        const std::vector<float> weights = {1 - w, w};
        glm::vec3 p, n;
        DualQuaternionSkinningJob job;
        job.joint_dual_quaternions = joints;
        job.influences = 2;
        job.joint_indices = indices;
        job.joint_weights = weights;
        job.vertex_count = 1;
        job.in_positions = {&rest.x};
        job.in_normals = {&rest_normal.x};
        job.out_positions = {&p.x};
        job.out_normals = {&n.x};
        ASSERT_TRUE(job.run());
        SkinningJob lbs;
        lbs.joint_matrices = matrices;
        lbs.influences = 2;
        lbs.joint_indices = indices;
        lbs.joint_weights = weights;
        lbs.vertex_count = 1;
        lbs.in_positions = {&rest.x};
        glm::vec3 lbs_p;
        lbs.out_positions = {&lbs_p.x};
        ASSERT_TRUE(lbs.run());

        SCOPED_TRACE(testing::Message() << "weight " << w);
        EXPECT_NEAR(distance_from_axis(p), 1.0f, 1e-5f);
        EXPECT_NEAR(p.x, 1.0f, 1e-5f);  // twist, no slide along the bone
        const glm::vec3 radial = glm::normalize(p - glm::vec3(p.x, 2, 3));
        EXPECT_NEAR(glm::dot(n, radial), 1.0f, 1e-5f);
        EXPECT_NEAR(distance_from_axis(lbs_p), std::abs(1 - 2 * w), 1e-5f);
        if (step == 5) {
            EXPECT_LT(distance_from_axis(lbs_p), 1e-6f);  // on the axis: the candy wrapper
        }
    }
}

// q and -q are the same rotation; blending them unflipped would cancel to nothing.
TEST(DualQuaternionSkinning, AntipodalJointsBlendAsTheSameMotion) {
    const glm::mat4 m = rigid(120, glm::vec3(1, -2, 0.5f), glm::vec3(3, -1, 2));
    DualQuaternion negated = convert(m);
    negated.real = -negated.real;
    negated.dual = -negated.dual;
    const std::vector<DualQuaternion> joints = {convert(m), negated};
    const std::vector<uint16_t> indices = {0, 1};
    const std::vector<float> weights = {0.5f, 0.5f};
    const glm::vec3 rest(0.3f, -0.7f, 1.1f);
    glm::vec3 p;
    DualQuaternionSkinningJob job;
    job.joint_dual_quaternions = joints;
    job.influences = 2;
    job.joint_indices = indices;
    job.joint_weights = weights;
    job.vertex_count = 1;
    job.in_positions = {&rest.x};
    job.out_positions = {&p.x};
    ASSERT_TRUE(job.run());
    EXPECT_LT(glm::distance(p, glm::vec3(m * glm::vec4(rest, 1))), 1e-5f);
}

// Padding influences have zero weight but still a joint. Here the zero-weight first influence is
// a half turn whose quaternion lies between the hemispheres of the two real ones (+-10 degrees
// about x): taking its hemisphere would flip one of them and blend a half turn about x; the
// heaviest influence's hemisphere gives their midpoint, no rotation.
TEST(DualQuaternionSkinning, ZeroWeightPaddingDoesNotChooseTheHemisphere) {
    std::vector<DualQuaternion> joints(3);
    joints[0].real = glm::normalize(glm::quat(0, 0.1f, 1, 0));
    joints[1].real = glm::angleAxis(glm::radians(10.0f), glm::vec3(1, 0, 0));
    joints[2].real = glm::angleAxis(glm::radians(-10.0f), glm::vec3(1, 0, 0));
    ASSERT_GT(glm::dot(joints[0].real, joints[1].real), 0.0f);
    ASSERT_LT(glm::dot(joints[0].real, joints[2].real), 0.0f);
    const std::vector<uint16_t> indices = {0, 1, 2};
    const std::vector<float> weights = {0, 0.5f, 0.5f};
    const glm::vec3 rest(0, 1, 0);
    glm::vec3 p;
    DualQuaternionSkinningJob job;
    job.joint_dual_quaternions = joints;
    job.influences = 3;
    job.joint_indices = indices;
    job.joint_weights = weights;
    job.vertex_count = 1;
    job.in_positions = {&rest.x};
    job.out_positions = {&p.x};
    ASSERT_TRUE(job.run());
    EXPECT_LT(glm::distance(p, rest), 1e-6f);
}

TEST(DualQuaternionSkinning, ValidateRejectsBadInput) {
    const Fixture f = make_fixture(4, 4, 4);
    std::vector<glm::vec3> p, n;
    const DualQuaternionSkinningJob job = make_job(f, 4, p, n);
    ASSERT_TRUE(job.validate());
    std::vector<DualQuaternionSkinningJob> bad(10, job);
    bad[0].joint_dual_quaternions = Span<const DualQuaternion>(f.joints.data(), 1);  // out of range
    bad[1].joint_dual_quaternions = {};
    bad[2].joint_weights = job.joint_weights.subspan(0, 15);
    bad[3].joint_indices = job.joint_indices.subspan(0, 15);
    bad[4].out_normals = {};  // normals in without normals out
    bad[5].influences = 9;
    bad[6].in_positions.stride = 8;
    bad[7].out_normals.stride = 4;
    bad[8].out_positions.data = nullptr;
    bad[9].out_positions.size = 3 * sizeof(glm::vec3);  // three of the four vertices
    for (size_t i = 0; i < bad.size(); ++i) {
        SCOPED_TRACE(testing::Message() << "case " << i);
        EXPECT_FALSE(bad[i].validate());
        EXPECT_FALSE(bad[i].run());
        EXPECT_EQ(p, std::vector<glm::vec3>(4, glm::vec3(0)));  // nothing written
    }
    DualQuaternionSkinningJob empty;
    empty.joint_dual_quaternions = f.joints;
    EXPECT_TRUE(empty.run());  // no vertices: nothing to check but the joints
}

TEST(DualQuaternionSkinning, InterleavedStridesGiveThePackedResult) {
    const uint32_t k = 4;
    const Fixture f = make_fixture(50, k, 5, /*scaled=*/true);
    std::vector<glm::vec3> p, n;
    ASSERT_TRUE(make_job(f, k, p, n).run());
    struct Vertex {
        float position[3], normal[3], uv[2];
    };
    std::vector<Vertex> in(50), out(50);
    for (size_t v = 0; v < 50; ++v) {
        for (int c = 0; c < 3; ++c) {
            in[v].position[c] = f.positions[v][c];
            in[v].normal[c] = f.normals[v][c];
        }
        in[v].uv[0] = in[v].uv[1] = out[v].uv[0] = out[v].uv[1] = 7.0f;
    }
    std::vector<glm::vec3> unused_p, unused_n;
    DualQuaternionSkinningJob job = make_job(f, k, unused_p, unused_n);
    job.in_positions = {in[0].position, sizeof(Vertex)};
    job.in_normals = {in[0].normal, sizeof(Vertex)};
    job.out_positions = {out[0].position, sizeof(Vertex)};
    job.out_normals = {out[0].normal, sizeof(Vertex)};
    ASSERT_TRUE(job.run());
    for (size_t v = 0; v < 50; ++v) {
        EXPECT_EQ(glm::vec3(out[v].position[0], out[v].position[1], out[v].position[2]), p[v]);
        EXPECT_EQ(glm::vec3(out[v].normal[0], out[v].normal[1], out[v].normal[2]), n[v]);
        EXPECT_EQ(out[v].uv[0], 7.0f);  // the other attributes are left alone
        EXPECT_EQ(out[v].uv[1], 7.0f);
    }
}

TEST(DualQuaternionSkinning, DeterministicAndThreadsOnRangesGiveTheSingleThreadResult) {
    const uint32_t k = 8;
    const Fixture f = make_fixture(10007, k, 6, /*scaled=*/true);
    std::vector<glm::vec3> p1, n1, p2, n2, p3, n3;
    ASSERT_TRUE(make_job(f, k, p1, n1).run());
    ASSERT_TRUE(make_job(f, k, p2, n2).run());
    EXPECT_EQ(p1, p2);
    EXPECT_EQ(n1, n2);
    const DualQuaternionSkinningJob whole = make_job(f, k, p3, n3);
    std::vector<std::thread> threads;
    const size_t parts = 4, per = (f.positions.size() + parts - 1) / parts;
    for (size_t t = 0; t < parts; ++t)
        threads.emplace_back([&, t] {
            const size_t begin = t * per, count = std::min(per, f.positions.size() - begin);
            DualQuaternionSkinningJob part = whole;
            part.vertex_count = count;
            part.joint_indices = whole.joint_indices.subspan(begin * k, count * k);
            part.joint_weights = whole.joint_weights.subspan(begin * k, count * k);
            part.in_positions.data += 3 * begin;
            part.in_normals.data += 3 * begin;
            part.out_positions.data += 3 * begin;
            part.out_normals.data += 3 * begin;
            EXPECT_TRUE(part.run());
        });
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(p1, p3);
    EXPECT_EQ(n1, n3);
}

}  // namespace
}  // namespace sweepskin
