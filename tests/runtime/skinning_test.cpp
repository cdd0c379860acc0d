#include "sweepskin/skinning.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <random>
#include <thread>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "vertex_stream.h"  // detail::skin_window: the sweep's skinning of scattered runs

namespace sweepskin {
namespace {

struct Fixture {
    std::vector<glm::mat4> joints;
    std::vector<uint16_t> indices;
    std::vector<float> weights;
    std::vector<glm::vec3> positions, normals;
};

// Random joint matrices (rotation, non-uniform scale, translation) and random 4-8 influences.
Fixture make_fixture(size_t vertices, uint32_t influences, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    Fixture f;
    for (int j = 0; j < 6; ++j) {
        const glm::vec3 axis =
            glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 1e-3f));
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(u(rng), u(rng), u(rng)));
        m = glm::rotate(m, 3.0f * u(rng), axis);
        f.joints.push_back(
            glm::scale(m, glm::vec3(1.0f + 0.5f * u(rng), 1.0f, 1.0f + 0.3f * u(rng))));
    }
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

SkinningJob make_job(const Fixture& f, uint32_t influences, std::vector<glm::vec3>& out_p,
                     std::vector<glm::vec3>& out_n) {
    out_p.assign(f.positions.size(), glm::vec3(0));
    out_n.assign(f.positions.size(), glm::vec3(0));
    SkinningJob job;
    job.joint_matrices = f.joints;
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

class SkinningInfluences : public ::testing::TestWithParam<uint32_t> {};

TEST_P(SkinningInfluences, MatchesBlendedMatrixAndInverseTranspose) {
    const uint32_t k = GetParam();
    const Fixture f = make_fixture(500, k, 7 + k);
    std::vector<glm::vec3> p, n;
    ASSERT_TRUE(make_job(f, k, p, n).run());
    for (size_t v = 0; v < f.positions.size(); ++v) {
        glm::mat4 m(0.0f);
        for (uint32_t i = 0; i < k; ++i) m += f.joints[f.indices[v * k + i]] * f.weights[v * k + i];
        const glm::vec3 ep = glm::vec3(m * glm::vec4(f.positions[v], 1));
        const glm::vec3 en = glm::normalize(glm::inverseTranspose(glm::mat3(m)) * f.normals[v]);
        EXPECT_NEAR(glm::distance(p[v], ep), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::distance(n[v], en), 0.0f, 1e-4f);
    }
}
INSTANTIATE_TEST_SUITE_P(Counts, SkinningInfluences, ::testing::Values(1u, 4u, 8u));

TEST(Skinning, MirroredJointKeepsNormalsOutward) {
    Fixture f = make_fixture(1, 1, 3);
    f.joints = {glm::scale(glm::mat4(1), glm::vec3(-1, 1, 1))};
    f.indices = {0};
    f.weights = {1};
    f.positions = {glm::vec3(1, 0, 0)};
    f.normals = {glm::vec3(1, 0, 0)};
    std::vector<glm::vec3> p, n;
    ASSERT_TRUE(make_job(f, 1, p, n).run());
    EXPECT_EQ(p[0], glm::vec3(-1, 0, 0));
    EXPECT_NEAR(glm::distance(n[0], glm::vec3(-1, 0, 0)), 0.0f, 1e-6f);
}

TEST(Skinning, RigidModeAndInterleavedStrides) {
    const Fixture f = make_fixture(10, 4, 1);
    struct Vertex {
        float position[3], normal[3], uv[2];
    };
    std::vector<Vertex> out(10);
    SkinningJob job;
    job.joint_matrices = Span<const glm::mat4>(&f.joints[2], 1);
    job.influences = 0;
    job.vertex_count = 10;
    job.in_positions = {&f.positions[0].x};
    job.in_normals = {&f.normals[0].x};
    job.out_positions = {out[0].position, sizeof(Vertex)};
    job.out_normals = {out[0].normal, sizeof(Vertex)};
    ASSERT_TRUE(job.run());
    for (size_t v = 0; v < 10; ++v) {
        const glm::vec3 e = glm::vec3(f.joints[2] * glm::vec4(f.positions[v], 1));
        EXPECT_NEAR(
            glm::distance(glm::vec3(out[v].position[0], out[v].position[1], out[v].position[2]), e),
            0, 1e-6f);
    }
}

TEST(Skinning, ValidateRejectsBadInput) {
    const Fixture f = make_fixture(4, 4, 2);
    std::vector<glm::vec3> p, n;
    SkinningJob job = make_job(f, 4, p, n);
    ASSERT_TRUE(job.validate());
    SkinningJob bad = job;
    bad.joint_matrices = Span<const glm::mat4>(f.joints.data(), 1);  // indices now out of range
    EXPECT_FALSE(bad.validate());
    EXPECT_FALSE(bad.run());
    bad = job;
    bad.joint_weights = bad.joint_weights.subspan(0, 3);
    EXPECT_FALSE(bad.validate());
    bad = job;
    bad.out_normals = {};
    EXPECT_FALSE(bad.validate());  // normals in without normals out
    bad = job;
    bad.influences = 9;
    EXPECT_FALSE(bad.validate());
    bad = job;
    bad.in_positions.stride = 4;
    EXPECT_FALSE(bad.validate());
}

// A stream that gives its size is checked against the vertex count: the last vertex's three
// floats must lie inside it.
TEST(Skinning, ValidateChecksTheStreamsSizes) {
    const Fixture f = make_fixture(4, 4, 2);
    std::vector<glm::vec3> p, n;
    SkinningJob job = make_job(f, 4, p, n);
    const size_t exact = 3 * sizeof(glm::vec3) + 3 * sizeof(float);  // four packed vertices
    for (VertexOutput* out : {&job.out_positions, &job.out_normals}) {
        out->size = exact;
        EXPECT_TRUE(job.validate());
        out->size = exact - sizeof(float);
        EXPECT_FALSE(job.validate());
        EXPECT_FALSE(job.run());
        out->size = exact;
    }
    job.in_positions.size = exact - 1;
    EXPECT_FALSE(job.validate());
    job.in_positions.size = 0;  // not given: the caller vouches for it
    EXPECT_TRUE(job.validate());
}

TEST(Skinning, ThreadsOnVertexRangesGiveTheSingleThreadResult) {
    const uint32_t k = 4;
    const Fixture f = make_fixture(10007, k, 11);
    std::vector<glm::vec3> p1, n1, p2, n2;
    ASSERT_TRUE(make_job(f, k, p1, n1).run());
    const SkinningJob whole = make_job(f, k, p2, n2);
    std::vector<std::thread> threads;
    const size_t parts = 4, per = (f.positions.size() + parts - 1) / parts;
    for (size_t t = 0; t < parts; ++t)
        threads.emplace_back([&, t] {
            const size_t begin = t * per, count = std::min(per, f.positions.size() - begin);
            SkinningJob part = whole;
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
    EXPECT_EQ(p1, p2);
    EXPECT_EQ(n1, n2);
}

// The SIMD kernels against a straightforward double-precision evaluation of the contract in
// skinning.h, on every influence count, both joint palettes (<= 256 joints and more), vertex
// counts that leave every tail length, and packed, interleaved and in-place streams.
struct SkinMesh {
    std::vector<glm::mat4> joints;
    uint32_t influences = 0;
    std::vector<uint16_t> indices;
    std::vector<float> weights;
    std::vector<glm::vec3> positions, normals;
};

// Well-conditioned blends (rotations within a radian, mild non-uniform scale), so that float
// and double agree to the tolerances; every other joint is mirrored, and a vertex only blends
// joints of one handedness, so mirrored and direct lanes mix inside each block of four.
SkinMesh make_mesh(size_t vertices, uint32_t influences, size_t joints, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    SkinMesh m;
    m.influences = influences;
    for (size_t j = 0; j < joints; ++j) {
        const glm::vec3 axis =
            glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 1e-3f));
        glm::mat4 t = glm::rotate(glm::translate(glm::mat4(1), glm::vec3(u(rng), u(rng), u(rng))),
                                  u(rng), axis);
        const float mirror = j % 2 ? -1.0f : 1.0f;
        m.joints.push_back(
            glm::scale(t, glm::vec3(mirror * (1.0f + 0.3f * u(rng)), 1.0f + 0.2f * u(rng), 1.0f)));
    }
    for (size_t v = 0; v < vertices; ++v) {
        m.positions.push_back(glm::vec3(u(rng), u(rng), u(rng)) * 2.0f);
        m.normals.push_back(glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f)));
        const size_t parity = rng() % 2;
        for (uint32_t k = 0; k < influences; ++k) {
            m.indices.push_back(static_cast<uint16_t>(2 * (rng() % (joints / 2)) + parity));
            m.weights.push_back(0.5f * (u(rng) + 1.0f) + 0.01f);  // need not sum to 1
        }
    }
    return m;
}

glm::vec3 read3(const float* base, size_t stride, size_t i) {
    const float* p =
        reinterpret_cast<const float*>(reinterpret_cast<const char*>(base) + i * stride);
    return glm::vec3(p[0], p[1], p[2]);
}

// out = (sum_k w_k M[j_k]) p; normals by the cofactor, sign-corrected and renormalized, or the
// input normal where the blended 3x3 block is singular.
void reference_skin(const SkinMesh& m, size_t v, glm::vec3* position, glm::vec3* normal) {
    glm::dmat4 b = m.influences == 0 ? glm::dmat4(m.joints[0]) : glm::dmat4(0.0);
    for (uint32_t k = 0; k < m.influences; ++k)
        b += glm::dmat4(m.joints[m.indices[v * m.influences + k]]) *
             double(m.weights[v * m.influences + k]);
    *position = glm::vec3(b * glm::dvec4(glm::dvec3(m.positions[v]), 1.0));
    const glm::dmat3 a(b);
    const glm::dvec3 c0 = glm::cross(a[1], a[2]), c1 = glm::cross(a[2], a[0]),
                     c2 = glm::cross(a[0], a[1]);
    const glm::dvec3 n(m.normals[v]);
    glm::dvec3 r = c0 * n.x + c1 * n.y + c2 * n.z;
    if (glm::dot(a[0], c0) < 0.0) r = -r;
    const double len2 = glm::dot(r, r);
    *normal = len2 > 0.0 ? glm::vec3(r / std::sqrt(len2)) : m.normals[v];
}

SkinningJob packed_job(const SkinMesh& m, std::vector<glm::vec3>& out_p,
                       std::vector<glm::vec3>& out_n) {
    out_p.assign(m.positions.size(), glm::vec3(0));
    out_n.assign(m.positions.size(), glm::vec3(0));
    SkinningJob job;
    job.joint_matrices = m.joints;
    job.influences = m.influences;
    job.joint_indices = m.indices;
    job.joint_weights = m.weights;
    job.vertex_count = m.positions.size();
    job.in_positions = {&m.positions[0].x};
    job.in_normals = {&m.normals[0].x};
    job.out_positions = {&out_p[0].x};
    job.out_normals = {&out_n[0].x};
    return job;
}

void expect_matches_reference(const SkinMesh& m, const float* p, size_t p_stride, const float* n,
                              size_t n_stride) {
    for (size_t v = 0; v < m.positions.size(); ++v) {
        glm::vec3 ep, en;
        reference_skin(m, v, &ep, &en);
        EXPECT_NEAR(glm::distance(read3(p, p_stride, v), ep), 0.0f, 1e-5f) << "vertex " << v;
        if (n) {
            EXPECT_NEAR(glm::distance(read3(n, n_stride, v), en), 0.0f, 1e-4f) << "vertex " << v;
        }
    }
}

class SkinningFastPath : public ::testing::TestWithParam<uint32_t> {};

TEST_P(SkinningFastPath, MatchesScalarReferenceOnPackedStreams) {
    const uint32_t k = GetParam();
    for (const size_t joints : {size_t(2), size_t(40), size_t(256), size_t(300)})
        for (const size_t vertices :
             {size_t(1), size_t(2), size_t(3), size_t(4), size_t(5), size_t(1003)}) {
            SCOPED_TRACE(testing::Message() << joints << " joints, " << vertices << " vertices");
            const SkinMesh m =
                make_mesh(vertices, k, joints, unsigned(100 * k + vertices + joints));
            std::vector<glm::vec3> p, n;
            ASSERT_TRUE(packed_job(m, p, n).run());
            expect_matches_reference(m, &p[0].x, sizeof(glm::vec3), &n[0].x, sizeof(glm::vec3));
        }
}

TEST_P(SkinningFastPath, MatchesScalarReferenceOnInterleavedStreams) {
    const uint32_t k = GetParam();
    const size_t count = 23;
    const SkinMesh m = make_mesh(count, k, 12, 5 + k);
    struct In {
        float uv[2], position[3], normal[3];
    };
    struct Out {  // normal before position, with padding the job must not touch
        float normal[3], pad, position[3], tag[2];
    };
    std::vector<In> in(count);
    for (size_t v = 0; v < count; ++v) {
        std::memcpy(in[v].position, &m.positions[v].x, sizeof in[v].position);
        std::memcpy(in[v].normal, &m.normals[v].x, sizeof in[v].normal);
    }
    for (const bool with_normals : {true, false}) {
        std::vector<Out> out(count);
        for (Out& o : out) o = {{-7, -7, -7}, 42, {-7, -7, -7}, {43, 44}};
        std::vector<glm::vec3> unused_p, unused_n;
        SkinningJob job = packed_job(m, unused_p, unused_n);
        job.in_positions = {in[0].position, sizeof(In)};
        job.out_positions = {out[0].position, sizeof(Out)};
        job.in_normals = {with_normals ? in[0].normal : nullptr, sizeof(In)};
        job.out_normals = {with_normals ? out[0].normal : nullptr, sizeof(Out)};
        ASSERT_TRUE(job.run());
        expect_matches_reference(m, out[0].position, sizeof(Out),
                                 with_normals ? out[0].normal : nullptr, sizeof(Out));
        for (const Out& o : out) {
            EXPECT_EQ(o.pad, 42);
            EXPECT_EQ(o.tag[0], 43);
            EXPECT_EQ(o.tag[1], 44);
            if (!with_normals) {
                EXPECT_EQ(o.normal[0], -7);
            }
        }
    }
}

TEST_P(SkinningFastPath, InPlaceNormalsMatchSeparateOutput) {
    const uint32_t k = GetParam();
    const SkinMesh m = make_mesh(37, k, 10, 9 + k);
    std::vector<glm::vec3> p, n;
    ASSERT_TRUE(packed_job(m, p, n).run());
    std::vector<glm::vec3> in_place = m.normals, p2, unused;
    SkinningJob job = packed_job(m, p2, unused);
    job.in_normals = {&in_place[0].x};
    job.out_normals = {&in_place[0].x};
    ASSERT_TRUE(job.run());
    EXPECT_EQ(in_place, n);
    EXPECT_EQ(p2, p);
}

// Lanes are independent: any split into ranges, whatever its offsets modulo four, gives the
// bits of the whole run.
TEST_P(SkinningFastPath, RangesGiveBitIdenticalResults) {
    const uint32_t k = GetParam();
    const SkinMesh m = make_mesh(103, k, 20, 13 + k);
    std::vector<glm::vec3> p, n, p2, n2;
    ASSERT_TRUE(packed_job(m, p, n).run());
    const SkinningJob whole = packed_job(m, p2, n2);
    const size_t cuts[] = {0, 1, 3, 6, 10, 15, 50, 51, 97, 103};
    for (size_t c = 0; c + 1 < std::size(cuts); ++c) {
        const size_t begin = cuts[c], count = cuts[c + 1] - cuts[c];
        SkinningJob part = whole;
        part.vertex_count = count;
        part.joint_indices = whole.joint_indices.subspan(begin * k, count * k);
        part.joint_weights = whole.joint_weights.subspan(begin * k, count * k);
        part.in_positions.data += 3 * begin;
        part.in_normals.data += 3 * begin;
        part.out_positions.data += 3 * begin;
        part.out_normals.data += 3 * begin;
        ASSERT_TRUE(part.run());
    }
    EXPECT_EQ(p2, p);
    EXPECT_EQ(n2, n);
}
// Streams of a SkinMesh `floats` floats apart (3: packed), each attribute in its own buffer;
// the outputs start as a sentinel that marks what the job did not write.
struct StridedStreams {
    size_t floats;
    std::vector<float> in_p, in_n, out_p, out_n;

    StridedStreams(const SkinMesh& m, size_t floats_per_vertex)
        : floats(floats_per_vertex),
          in_p(m.positions.size() * floats, 0.5f),
          in_n(in_p.size(), 0.5f),
          out_p(in_p.size(), -7.0f),
          out_n(in_p.size(), -7.0f) {
        for (size_t v = 0; v < m.positions.size(); ++v)
            for (int c = 0; c < 3; ++c)
                in_p[v * floats + c] = m.positions[v][c], in_n[v * floats + c] = m.normals[v][c];
    }

    // A job over vertices [first, first + count).
    SkinningJob job(const SkinMesh& m, size_t first, size_t count) {
        const size_t k = m.influences, bytes = floats * sizeof(float), at = first * floats;
        SkinningJob job;
        job.joint_matrices = m.joints;
        job.influences = m.influences;
        job.joint_indices = Span<const uint16_t>(m.indices).subspan(first * k, count * k);
        job.joint_weights = Span<const float>(m.weights).subspan(first * k, count * k);
        job.vertex_count = count;
        job.in_positions = {&in_p[at], bytes};
        job.in_normals = {&in_n[at], bytes};
        job.out_positions = {&out_p[at], bytes};
        job.out_normals = {&out_n[at], bytes};
        return job;
    }
};

// The sweep skins scattered runs of a primitive (the vertices off the limbs) in one
// skin_window, whose steps of four lanes take vertices from two or more runs, lane by lane.
// Whichever lane and step a vertex lands in, it gets the bits of a job over it alone and of
// the job over the whole mesh, and no vertex outside the runs is written; with windows that
// start inside a run, packed and interleaved strides, both palettes.
TEST_P(SkinningFastPath, ScatteredRunsGiveEachVertexItsOwnBits) {
    const uint32_t k = GetParam();
    const size_t count = 40;
    // Lengths 1, 2, 3, 5, 1, 8 (two whole steps), 2, 4 and 3 with gaps of 1 to 3; the last
    // ends at the mesh's end.
    const std::vector<VertexRange> runs = {{0, 1},   {2, 4},   {7, 10},  {11, 16}, {17, 18},
                                           {19, 27}, {28, 30}, {31, 35}, {37, 40}};
    const std::pair<size_t, size_t> windows[] = {{0, 40}, {1, 39}, {3, 30}, {8, 9}, {12, 27}};
    for (const size_t joints : {size_t(20), size_t(300)})
        for (const size_t floats : {size_t(3), size_t(8)}) {
            const SkinMesh m = make_mesh(count, k, joints, unsigned(31 + k + joints + floats));
            StridedStreams whole(m, floats), alone(m, floats);
            ASSERT_TRUE(whole.job(m, 0, count).run());
            for (size_t v = 0; v < count; ++v) ASSERT_TRUE(alone.job(m, v, 1).run());
            for (const auto& [first, n] : windows) {
                SCOPED_TRACE(testing::Message() << joints << " joints, stride " << floats
                                                << ", window " << first << " + " << n);
                StridedStreams runs_only(m, floats);
                ASSERT_TRUE(detail::skin_window(runs_only.job(m, first, n),
                                                {Span<const VertexRange>(runs), first, n}));
                for (size_t v = 0; v < count; ++v) {
                    const bool skinned =
                        v >= first && v < first + n &&
                        std::any_of(runs.begin(), runs.end(), [&](const VertexRange& r) {
                            return v >= r.begin && v < r.end;
                        });
                    const size_t at = v * floats;
                    for (const auto& [out, expected] :
                         {std::pair(&runs_only.out_p, &alone.out_p),
                          std::pair(&runs_only.out_n, &alone.out_n)}) {
                        const float* got = &(*out)[at];
                        if (!skinned) {
                            EXPECT_TRUE(got[0] == -7.0f && got[1] == -7.0f && got[2] == -7.0f)
                                << "wrote vertex " << v;
                            continue;
                        }
                        EXPECT_EQ(std::memcmp(got, &(*expected)[at], 3 * sizeof(float)), 0)
                            << "vertex " << v;
                    }
                    if (skinned) {
                        EXPECT_EQ(std::memcmp(&runs_only.out_p[at], &whole.out_p[at], 12), 0) << v;
                        EXPECT_EQ(std::memcmp(&runs_only.out_n[at], &whole.out_n[at], 12), 0) << v;
                    }
                }
            }
        }
}

INSTANTIATE_TEST_SUITE_P(Counts, SkinningFastPath, ::testing::Range(0u, 9u));

TEST(Skinning, SingularBlendKeepsTheInputNormal) {
    SkinMesh m = make_mesh(6, 4, 8, 17);
    std::fill(m.weights.begin() + 2 * 4, m.weights.begin() + 3 * 4, 0.0f);  // vertex 2: zero matrix
    std::vector<glm::vec3> p, n;
    ASSERT_TRUE(packed_job(m, p, n).run());
    EXPECT_EQ(p[2], glm::vec3(0));
    EXPECT_EQ(n[2], m.normals[2]);
    expect_matches_reference(m, &p[0].x, sizeof(glm::vec3), &n[0].x, sizeof(glm::vec3));
}

TEST(Skinning, IndexCheckCoversEveryPositionOfTheVectorizedScan) {
    const SkinMesh m =
        make_mesh(45, 4, 30, 19);  // 180 indices: blocks of 32, of 8 and a scalar tail
    std::vector<glm::vec3> p, n;
    for (size_t bad = 0; bad < m.indices.size(); ++bad) {
        SkinMesh broken = m;
        broken.indices[bad] = 30;
        SkinningJob job = packed_job(broken, p, n);
        ASSERT_FALSE(job.validate()) << bad;
        ASSERT_FALSE(job.run()) << bad;
        EXPECT_EQ(p[0], glm::vec3(0)) << "run() wrote before failing";
        broken.indices[bad] = 29;
        EXPECT_TRUE(packed_job(broken, p, n).validate()) << bad;
    }
}

}  // namespace
}  // namespace sweepskin
