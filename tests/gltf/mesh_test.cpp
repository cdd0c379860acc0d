// Mesh attributes: component types, indices, strides, primitive modes, computed normals and
// KHR_mesh_quantization.
#include <algorithm>
#include <array>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "gltf_builder.h"

namespace sweepskin::test {
namespace {

using ::testing::ElementsAre;

constexpr int kTriangleStrip = 5;
constexpr int kTriangleFan = 6;

// Puts a mesh of one primitive on a node, loads the file and returns that primitive.
Primitive load_mesh(GltfBuilder& b, const nlohmann::json& attributes, int indices = -1,
                    int mode = -1) {
    b.add_node({{"mesh", b.add_mesh(attributes, indices, mode)}});
    LoadResult r = load_bytes(b.glb());
    EXPECT_TRUE(r.ok) << r.error;
    if (!r.ok || r.scene.meshes.empty() || r.scene.meshes[0].primitives.empty()) return {};
    return std::move(r.scene.meshes[0].primitives[0]);
}

// Triangles rotated so each starts at its smallest index: the same winding compares equal.
std::vector<std::array<uint32_t, 3>> canonical_triangles(const std::vector<uint32_t>& indices) {
    std::vector<std::array<uint32_t, 3>> out;
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        std::array<uint32_t, 3> tri = {indices[t], indices[t + 1], indices[t + 2]};
        std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        out.push_back(tri);
    }
    return out;
}

void expect_all_normals(const Primitive& p, const glm::vec3& expected) {
    ASSERT_EQ(p.normals.size(), p.positions.size());
    for (const glm::vec3& n : p.normals) EXPECT_TRUE(is_near(n, expected));
}

TEST(Mesh, FloatPositionsNormalsAndTexcoords) {
    GltfBuilder b;
    const Primitive p = load_mesh(
        b, {{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
            {"NORMAL", b.add_accessor(std::vector<float>{0, 0, 1, 0, 0, 2, 3, 0, 4}, "VEC3")},
            {"TEXCOORD_0", b.add_accessor(std::vector<float>{0, 0, 1, 0, 0.5f, 1}, "VEC2")}});
    EXPECT_THAT(p.positions,
                ElementsAre(glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)));
    ASSERT_EQ(p.normals.size(), 3u);
    EXPECT_TRUE(is_near(p.normals[0], {0, 0, 1}));
    EXPECT_TRUE(is_near(p.normals[1], {0, 0, 1}));  // stored normals are made unit length
    EXPECT_TRUE(is_near(p.normals[2], {0.6f, 0, 0.8f}));
    EXPECT_THAT(p.uvs, ElementsAre(glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0.5f, 1)));
    EXPECT_THAT(p.indices, ElementsAre(0, 1, 2));
    EXPECT_EQ(p.influences, 0u);
    EXPECT_TRUE(p.joints.empty());
    EXPECT_EQ(p.material, -1);
}

// TANGENT as glTF defines it (xyz unit, w the bitangent's sign), cleaned up as exporters need:
// xyz made unit and perpendicular to the normal (any perpendicular where it is degenerate), w
// rounded to +-1; a morph target's TANGENT deltas kept.
TEST(Mesh, TangentsAreUnitPerpendicularAndSigned) {
    GltfBuilder b;
    const std::vector<float> tangents = {2, 0, 0, 1, 1, 0, 1, -0.99f, 0, 0, 0, 1};
    const std::vector<float> target_tangents = {0, 1, 0, 0, 1, 0, 0, 1, 0};
    const int mesh = b.add_mesh(
        {{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
         {"NORMAL", b.add_accessor(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3")},
         {"TANGENT", b.add_accessor(tangents, "VEC4")}});
    b.doc()["meshes"][mesh]["primitives"][0]["targets"] = {
        {{"TANGENT", b.add_accessor(target_tangents, "VEC3")}}};
    b.add_node({{"mesh", mesh}});
    const LoadResult r = load_bytes(b.glb());
    ASSERT_TRUE(r.ok) << r.error;
    const Primitive& p = r.scene.meshes[0].primitives[0];
    ASSERT_EQ(p.tangents.size(), 3u);
    EXPECT_EQ(p.tangents[0], glm::vec4(1, 0, 0, 1));
    EXPECT_TRUE(is_near(glm::vec3(p.tangents[1]), {1, 0, 0}));  // its z was along the normal
    EXPECT_EQ(p.tangents[1].w, -1.0f);
    EXPECT_NEAR(glm::dot(glm::vec3(p.tangents[2]), {0, 0, 1}), 0.0f, 1e-6f);  // was zero
    EXPECT_NEAR(glm::length(glm::vec3(p.tangents[2])), 1.0f, 1e-6f);
    ASSERT_EQ(p.targets.size(), 1u);
    EXPECT_EQ(p.targets[0].tangents.size(), 3u);
}

// Without NORMAL the loader computes flat normals, and glTF has TANGENT ignored with them; a
// TANGENT that is not VEC4 is refused.
TEST(Mesh, TangentsNeedNormalsAndFourComponents) {
    GltfBuilder b;
    const Primitive p =
        load_mesh(b, {{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
                      {"TANGENT", b.add_accessor(std::vector<float>(12, 0.5f), "VEC4")}});
    EXPECT_TRUE(p.tangents.empty());
    GltfBuilder c;
    c.add_node({{"mesh", c.add_mesh({{"POSITION", c.add_accessor(kTrianglePositions, "VEC3")},
                                     {"NORMAL", c.add_accessor(kTrianglePositions, "VEC3")},
                                     {"TANGENT", c.add_accessor(kTrianglePositions, "VEC3")}})}});
    const LoadResult r = load_bytes(c.glb());
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("TANGENT that is not VEC4"), std::string::npos) << r.error;
}

template <typename T>
class NormalizedTexcoord : public testing::Test {};
using UnsignedNormTypes = testing::Types<uint8_t, uint16_t>;
TYPED_TEST_SUITE(NormalizedTexcoord, UnsignedNormTypes);

TYPED_TEST(NormalizedTexcoord, MapsToUnitRange) {
    constexpr TypeParam kMax = std::numeric_limits<TypeParam>::max();
    constexpr TypeParam kFifth = kMax / 5;  // exactly 0.2 for both 255 and 65535
    GltfBuilder b;
    const std::vector<TypeParam> uv = {0, kMax, kFifth, 2 * kFifth, kMax, 0};
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
                                      {"TEXCOORD_0", b.add_accessor(uv, "VEC2", true)}});
    ASSERT_EQ(p.uvs.size(), 3u);
    EXPECT_FLOAT_EQ(p.uvs[0].x, 0.0f);
    EXPECT_FLOAT_EQ(p.uvs[0].y, 1.0f);
    EXPECT_FLOAT_EQ(p.uvs[1].x, 0.2f);
    EXPECT_FLOAT_EQ(p.uvs[1].y, 0.4f);
    EXPECT_FLOAT_EQ(p.uvs[2].x, 1.0f);
    EXPECT_FLOAT_EQ(p.uvs[2].y, 0.0f);
}

const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

template <typename T>
class IndexType : public testing::Test {};
using IndexTypes = testing::Types<uint8_t, uint16_t, uint32_t>;
TYPED_TEST_SUITE(IndexType, IndexTypes);

TYPED_TEST(IndexType, TriangleListIsKept) {
    GltfBuilder b;
    const std::vector<TypeParam> indices = {0, 1, 2, 0, 2, 3};
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(kQuad, "VEC3")}},
                                  b.add_accessor(indices, "SCALAR"));
    EXPECT_THAT(p.indices, ElementsAre(0, 1, 2, 0, 2, 3));
    expect_all_normals(p, {0, 0, 1});
}

TEST(Mesh, NoIndicesMeansSequentialTriangles) {
    GltfBuilder b;
    std::vector<float> two_triangles = kTrianglePositions;
    for (const float x : kTrianglePositions) two_triangles.push_back(x + 5.0f);
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(two_triangles, "VEC3")}});
    EXPECT_THAT(p.indices, ElementsAre(0, 1, 2, 3, 4, 5));
}

TEST(Mesh, InterleavedAttributesHonourByteStride) {
    struct Vertex {
        float position[3];
        float normal[3];
        float uv[2];
    };
    const std::vector<Vertex> vertices = {{{0, 0, 0}, {0, 0, 1}, {0, 0}},
                                          {{1, 0, 0}, {0, 1, 0}, {1, 0}},
                                          {{0, 1, 0}, {1, 0, 0}, {0, 1}}};
    GltfBuilder b;
    const int view = b.add_view(vertices, sizeof(Vertex));
    const Primitive p = load_mesh(
        b,
        {{"POSITION", b.add_accessor_on_view(view, kFloat, "VEC3", 3, offsetof(Vertex, position))},
         {"NORMAL", b.add_accessor_on_view(view, kFloat, "VEC3", 3, offsetof(Vertex, normal))},
         {"TEXCOORD_0", b.add_accessor_on_view(view, kFloat, "VEC2", 3, offsetof(Vertex, uv))}});
    EXPECT_THAT(p.positions,
                ElementsAre(glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)));
    EXPECT_THAT(p.normals, ElementsAre(glm::vec3(0, 0, 1), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0)));
    EXPECT_THAT(p.uvs, ElementsAre(glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)));
}

TEST(Mesh, TriangleStripBecomesCounterClockwiseTriangles) {
    GltfBuilder b;
    // Zig-zag order: (0,0) (1,0) (0,1) (1,1).
    const std::vector<float> strip = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const Primitive p =
        load_mesh(b, {{"POSITION", b.add_accessor(strip, "VEC3")}}, -1, kTriangleStrip);
    using Tri = std::array<uint32_t, 3>;
    EXPECT_THAT(canonical_triangles(p.indices), ElementsAre(Tri{0, 1, 2}, Tri{1, 3, 2}));
    expect_all_normals(p, {0, 0, 1});
}

TEST(Mesh, IndexedTriangleFanBecomesTriangles) {
    GltfBuilder b;
    const std::vector<uint16_t> fan = {3, 0, 1, 2};  // centre first, around counter-clockwise
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(kQuad, "VEC3")}},
                                  b.add_accessor(fan, "SCALAR"), kTriangleFan);
    using Tri = std::array<uint32_t, 3>;
    EXPECT_THAT(canonical_triangles(p.indices), ElementsAre(Tri{0, 1, 3}, Tri{1, 2, 3}));
    expect_all_normals(p, {0, 0, 1});
}

TEST(Mesh, MissingNormalsAreAreaWeightedFaceNormals) {
    GltfBuilder b;
    // A fold along the x axis: a triangle facing +z (area 1/2) and one facing +y (area 1).
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2};
    const std::vector<uint16_t> indices = {0, 1, 2, 0, 3, 1};
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(positions, "VEC3")}},
                                  b.add_accessor(indices, "SCALAR"));
    ASSERT_EQ(p.normals.size(), 4u);
    const glm::vec3 shared = glm::normalize(glm::vec3(0, 2, 1));
    EXPECT_TRUE(is_near(p.normals[0], shared));
    EXPECT_TRUE(is_near(p.normals[1], shared));
    EXPECT_TRUE(is_near(p.normals[2], {0, 0, 1}));
    EXPECT_TRUE(is_near(p.normals[3], {0, 1, 0}));
}

TEST(Mesh, IndexPastTheVerticesIsRejected) {
    GltfBuilder b;
    const std::vector<uint16_t> indices = {0, 1, 3};
    b.add_node({{"mesh", b.add_mesh({{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")}},
                                    b.add_accessor(indices, "SCALAR"))}});
    const LoadResult r = load_bytes(b.glb(), "bad_index.glb");
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(is_one_sentence_naming(r.error, "bad_index.glb"));
}

// KHR_mesh_quantization: positions and normals as (normalized) integers. Each VEC3 is padded to
// a 4-byte boundary, as the extension requires of vertex attributes.
template <typename T>
int add_padded_vec3(GltfBuilder& b, const std::vector<T>& xyz, bool normalized) {
    std::vector<T> padded;
    for (size_t i = 0; i + 2 < xyz.size(); i += 3) {
        padded.insert(padded.end(), {xyz[i], xyz[i + 1], xyz[i + 2]});
        padded.resize(padded.size() + (4 - (3 * sizeof(T)) % 4) % 4 / sizeof(T), 0);
    }
    const size_t stride = (3 * sizeof(T) + 3) & ~size_t(3);
    return b.add_accessor_on_view(b.add_view(padded, stride), component_type_of<T>(), "VEC3",
                                  xyz.size() / 3, 0, normalized);
}

template <typename T>
float dequantized(T raw, bool normalized) {
    if (!normalized) return float(raw);
    return std::max(float(raw) / float(std::numeric_limits<T>::max()), -1.0f);
}

template <typename T>
class QuantizedPositions : public testing::Test {};
using QuantizedTypes = testing::Types<int8_t, uint8_t, int16_t, uint16_t>;
TYPED_TEST_SUITE(QuantizedPositions, QuantizedTypes);

TYPED_TEST(QuantizedPositions, NormalizedAndNot) {
    constexpr TypeParam kMin = std::numeric_limits<TypeParam>::min();
    constexpr TypeParam kMax = std::numeric_limits<TypeParam>::max();
    const std::vector<TypeParam> raw = {0, 1, 2, kMax, kMin, 3, 5, kMax, kMin};
    for (const bool normalized : {false, true}) {
        SCOPED_TRACE(normalized ? "normalized" : "not normalized");
        GltfBuilder b;
        b.use_extension("KHR_mesh_quantization", true);
        const Primitive p = load_mesh(b, {{"POSITION", add_padded_vec3(b, raw, normalized)}});
        ASSERT_EQ(p.positions.size(), 3u);
        for (size_t i = 0; i < raw.size(); ++i)
            EXPECT_FLOAT_EQ(p.positions[i / 3][int(i % 3)], dequantized(raw[i], normalized)) << i;
    }
}

template <typename T>
class QuantizedNormals : public testing::Test {};
using SignedNormTypes = testing::Types<int8_t, int16_t>;
TYPED_TEST_SUITE(QuantizedNormals, SignedNormTypes);

TYPED_TEST(QuantizedNormals, NormalizedSignedIntegers) {
    constexpr TypeParam kMax = std::numeric_limits<TypeParam>::max();
    constexpr TypeParam kMin = std::numeric_limits<TypeParam>::min();
    GltfBuilder b;
    b.use_extension("KHR_mesh_quantization", true);
    const std::vector<TypeParam> normals = {0, 0, kMax, kMin, 0, 0, 0, kMax, kMax};
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
                                      {"NORMAL", add_padded_vec3(b, normals, true)}});
    ASSERT_EQ(p.normals.size(), 3u);
    EXPECT_TRUE(is_near(p.normals[0], {0, 0, 1}));
    EXPECT_TRUE(is_near(p.normals[1], {-1, 0, 0}));
    EXPECT_TRUE(is_near(p.normals[2], glm::normalize(glm::vec3(0, 1, 1))));
}

TEST(Mesh, QuantizedTexcoordsWithoutNormalization) {
    GltfBuilder b;
    b.use_extension("KHR_mesh_quantization", true);
    const std::vector<uint16_t> uv = {0, 1, 2, 3, 400, 65535};
    const Primitive p = load_mesh(b, {{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
                                      {"TEXCOORD_0", b.add_accessor(uv, "VEC2")}});
    EXPECT_THAT(p.uvs, ElementsAre(glm::vec2(0, 1), glm::vec2(2, 3), glm::vec2(400, 65535)));
}

// Quantized skinned meshes carry their dequantization in the inverse bind matrices, since the
// skinned node's own transform does not apply.
TEST(Mesh, QuantizedSkinDequantizesThroughInverseBind) {
    GltfBuilder b;
    b.use_extension("KHR_mesh_quantization", true);
    const std::vector<int16_t> raw = {0, 0, 0, 1000, 0, 0, 0, 1000, 0};
    const glm::mat4 dequantize = glm::scale(glm::mat4(1.0f), glm::vec3(0.002f));
    const glm::vec3 joint_at(0, 5, 0);
    const glm::mat4 inverse_bind = glm::translate(glm::mat4(1.0f), -joint_at) * dequantize;
    const int joint = b.add_node({{"translation", json_of(joint_at)}});
    const std::vector<uint8_t> joints(12, 0);
    const std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    const int mesh = b.add_mesh({{"POSITION", add_padded_vec3(b, raw, false)},
                                 {"JOINTS_0", b.add_accessor(joints, "VEC4")},
                                 {"WEIGHTS_0", b.add_accessor(weights, "VEC4")}});
    const int skin =
        b.add_skin({joint}, b.add_accessor(flatten(std::vector<glm::mat4>{inverse_bind}), "MAT4"));
    b.add_node({{"mesh", mesh}, {"skin", skin}, {"scale", {500, 500, 500}}});
    const LoadResult r = load_bytes(b.glb());
    ASSERT_TRUE(r.ok) << r.error;
    ScenePose pose = make_pose(r.scene);
    update_matrices(r.scene, pose);
    const Deformed d = deform(r.scene, pose, 0);
    EXPECT_TRUE(is_near(d.positions[0], {0, 0, 0}));
    EXPECT_TRUE(is_near(d.positions[1], {2, 0, 0}));
    EXPECT_TRUE(is_near(d.positions[2], {0, 2, 0}));
}

}  // namespace
}  // namespace sweepskin::test
