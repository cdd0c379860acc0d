// Compressed glTF (KHR_draco_mesh_compression, EXT_meshopt_compression) on small files encoded
// here with Draco's and meshoptimizer's own encoders: they decode to what the uncompressed file
// holds (exactly where the encoding is lossless, else within its quantization), and truncated or
// corrupt compressed data gives one sentence naming the file and the problem, never a crash (CI
// runs these under ASan/UBSan). The fixtures compressed by gltf-pipeline and gltfpack are tested
// in tests/tools/compressed_test.cpp.
#include <draco/compression/encode.h>
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gltf_builder.h"

namespace sweepskin::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

constexpr char kDraco[] = "KHR_draco_mesh_compression";
constexpr char kMeshopt[] = "EXT_meshopt_compression";

// A strip of four rows of two vertices bending between two joints, as SimpleSkin's.
struct Strip {
    std::vector<float> positions, normals, weights;
    std::vector<uint16_t> joints;
    std::vector<uint32_t> indices;
    size_t vertices() const { return positions.size() / 3; }
};

Strip strip() {
    Strip s;
    for (int row = 0; row < 4; ++row)
        for (const float x : {-0.5f, 0.5f}) {
            const float y = 0.5f * float(row), w = std::min(1.0f, float(row) / 3.0f);
            const float length = std::sqrt(0.09f * x * x + 1.0f);
            s.positions.insert(s.positions.end(), {x, y, 0.1f * x * y});
            s.normals.insert(s.normals.end(), {-0.3f * x / length, 0.0f, 1.0f / length});
            s.joints.insert(s.joints.end(), {0, 1, 0, 0});
            s.weights.insert(s.weights.end(), {1.0f - w, w, 0.0f, 0.0f});
        }
    for (uint32_t r = 0; r < 3; ++r)
        s.indices.insert(s.indices.end(),
                         {2 * r, 2 * r + 1, 2 * r + 3, 2 * r, 2 * r + 3, 2 * r + 2});
    return s;
}

// Two joints, the second animated, and a node drawing `mesh` skinned to them.
void add_skinned_node(GltfBuilder& b, int mesh) {
    const int tip = b.add_node({{"name", "tip"}, {"translation", {0, 1, 0}}});
    const int root = b.add_node({{"name", "root"}, {"children", {tip}}});
    b.add_node({{"mesh", mesh}, {"skin", b.add_skin({root, tip})}});
}

Scene uncompressed(const Strip& s) {
    GltfBuilder b;
    std::vector<uint16_t> indices(s.indices.begin(), s.indices.end());
    add_skinned_node(b, b.add_mesh({{"POSITION", b.add_accessor(s.positions, "VEC3")},
                                    {"NORMAL", b.add_accessor(s.normals, "VEC3")},
                                    {"JOINTS_0", b.add_accessor(s.joints, "VEC4")},
                                    {"WEIGHTS_0", b.add_accessor(s.weights, "VEC4")}},
                                   b.add_accessor(indices, "SCALAR")));
    const LoadResult r = load_bytes(b.glb());
    EXPECT_TRUE(r.ok) << r.error;
    return r.scene;
}

// ---- Draco ----------------------------------------------------------------------------------

// The strip as one Draco mesh, attributes in the order POSITION, NORMAL, JOINTS_0, WEIGHTS_0
// (their unique ids 0 to 3). Sequential encoding (speed 10) keeps the vertex order; without
// quantization it is lossless.
std::vector<uint8_t> draco_encoded(const Strip& s, int position_bits) {
    draco::Mesh mesh;
    const auto n = static_cast<uint32_t>(s.vertices());
    mesh.set_num_points(n);
    auto add = [&](draco::GeometryAttribute::Type type, draco::DataType data_type, int components,
                   const void* values, size_t element_size) {
        draco::GeometryAttribute attribute;
        attribute.Init(type, nullptr, static_cast<uint8_t>(components), data_type, false,
                       static_cast<int64_t>(element_size), 0);
        const int id = mesh.AddAttribute(attribute, true, n);
        for (uint32_t v = 0; v < n; ++v)
            mesh.attribute(id)->SetAttributeValue(
                draco::AttributeValueIndex(v),
                static_cast<const uint8_t*>(values) + v * element_size);
    };
    add(draco::GeometryAttribute::POSITION, draco::DT_FLOAT32, 3, s.positions.data(), 12);
    add(draco::GeometryAttribute::NORMAL, draco::DT_FLOAT32, 3, s.normals.data(), 12);
    add(draco::GeometryAttribute::GENERIC, draco::DT_UINT16, 4, s.joints.data(), 8);
    add(draco::GeometryAttribute::GENERIC, draco::DT_FLOAT32, 4, s.weights.data(), 16);
    for (size_t i = 0; i < s.indices.size(); i += 3)
        mesh.AddFace({draco::PointIndex(s.indices[i]), draco::PointIndex(s.indices[i + 1]),
                      draco::PointIndex(s.indices[i + 2])});
    draco::Encoder encoder;
    encoder.SetSpeedOptions(10, 10);
    if (position_bits)
        encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, position_bits);
    draco::EncoderBuffer buffer;
    EXPECT_TRUE(encoder.EncodeMeshToBuffer(mesh, &buffer).ok());
    return {buffer.data(), buffer.data() + buffer.size()};
}

// A file of the strip compressed as gltf-pipeline writes it: accessors without buffer views, the
// Draco data in a view of its own.
GltfBuilder draco_file(const std::vector<uint8_t>& encoded, size_t vertices, size_t indices) {
    GltfBuilder b;
    const int data = b.add_view(encoded.data(), encoded.size());
    const json attributes = {
        {"POSITION", b.add_accessor_on_view(-1, kFloat, "VEC3", vertices)},
        {"NORMAL", b.add_accessor_on_view(-1, kFloat, "VEC3", vertices)},
        {"JOINTS_0", b.add_accessor_on_view(-1, kUnsignedShort, "VEC4", vertices)},
        {"WEIGHTS_0", b.add_accessor_on_view(-1, kFloat, "VEC4", vertices)}};
    const int mesh =
        b.add_mesh(attributes, b.add_accessor_on_view(-1, kUnsignedShort, "SCALAR", indices));
    b.doc()["meshes"][mesh]["primitives"][0]["extensions"][kDraco] = {
        {"bufferView", data},
        {"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"JOINTS_0", 2}, {"WEIGHTS_0", 3}}}};
    b.use_extension(kDraco, true);
    add_skinned_node(b, mesh);
    return b;
}

void expect_same_primitive(const Primitive& actual, const Primitive& expected, float tolerance) {
    ASSERT_EQ(actual.positions.size(), expected.positions.size());
    for (size_t v = 0; v < expected.positions.size(); ++v) {
        EXPECT_TRUE(is_near(actual.positions[v], expected.positions[v], tolerance)) << v;
        EXPECT_TRUE(is_near(actual.normals[v], expected.normals[v], 1e-6f)) << v;
    }
    EXPECT_EQ(actual.indices, expected.indices);
    EXPECT_EQ(actual.joints, expected.joints);
    EXPECT_EQ(actual.weights, expected.weights);
}

TEST(Draco, LosslessPrimitiveDecodesToTheUncompressedOne) {
    const Strip s = strip();
    const GltfBuilder b = draco_file(draco_encoded(s, 0), s.vertices(), s.indices.size());
    const Primitive expected = uncompressed(s).meshes[0].primitives[0];
    for (const auto& [bytes, name] :
         {std::pair(b.glb(), "draco.glb"), std::pair(b.gltf_embedded(), "draco.gltf")}) {
        SCOPED_TRACE(name);
        const LoadResult r = load_bytes(bytes, name);
        ASSERT_TRUE(r.ok) << r.error;
        expect_same_primitive(r.scene.meshes[0].primitives[0], expected, 0.0f);
    }
}

TEST(Draco, QuantizedPositionsAreWithinHalfAStep) {
    const Strip s = strip();
    const int bits = 11;
    const LoadResult r =
        load_bytes(draco_file(draco_encoded(s, bits), s.vertices(), s.indices.size()).glb());
    ASSERT_TRUE(r.ok) << r.error;
    // Draco quantizes over the largest extent of the bounding box (here 1.5, along y).
    const float step = 1.5f / float((1 << bits) - 1);
    expect_same_primitive(r.scene.meshes[0].primitives[0], uncompressed(s).meshes[0].primitives[0],
                          0.5f * step * 1.0001f);
}

void expect_rejected(const std::vector<uint8_t>& bytes, const std::string& name,
                     const std::string& reason) {
    const LoadResult r = load_bytes(bytes, name);
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(is_one_sentence_naming(r.error, name));
    EXPECT_THAT(r.error, HasSubstr(reason));
}

TEST(Draco, EveryTruncationIsRejected) {
    const Strip s = strip();
    const std::vector<uint8_t> encoded = draco_encoded(s, 11);
    for (size_t size = 1; size < encoded.size(); ++size) {
        SCOPED_TRACE(size);
        const std::vector<uint8_t> cut(encoded.begin(), encoded.begin() + std::ptrdiff_t(size));
        expect_rejected(draco_file(cut, s.vertices(), s.indices.size()).glb(), "cut.glb", kDraco);
    }
}

// Every single corrupted byte of a GLB's BIN chunk, here all compressed data, either still loads
// or is refused cleanly; nothing crashes.
void expect_corruption_never_crashes(const std::vector<uint8_t>& glb) {
    uint32_t json_length;
    std::memcpy(&json_length, &glb[12], 4);
    for (size_t at = 20 + json_length + 8; at < glb.size(); ++at)
        for (const uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xff)}) {
            std::vector<uint8_t> bytes = glb;
            bytes[at] ^= flip;
            const LoadResult r = load_bytes(bytes, "corrupt.glb");
            if (!r.ok) {
                EXPECT_TRUE(is_one_sentence_naming(r.error, "corrupt.glb")) << "byte " << at;
            }
        }
}

TEST(Draco, CorruptDataNeverCrashes) {
    const Strip s = strip();
    expect_corruption_never_crashes(
        draco_file(draco_encoded(s, 11), s.vertices(), s.indices.size()).glb());
}

TEST(Draco, InconsistentExtensionsAreNamed) {
    const Strip s = strip();
    const std::vector<uint8_t> encoded = draco_encoded(s, 11);
    auto with = [&](auto change) {
        GltfBuilder b = draco_file(encoded, s.vertices(), s.indices.size());
        change(b.doc());
        return b.glb();
    };
    auto draco = [](json& doc) -> json& {
        return doc["meshes"][0]["primitives"][0]["extensions"][kDraco];
    };
    expect_rejected(with([&](json& d) { draco(d)["attributes"]["NORMAL"] = 9; }), "id.glb",
                    "NORMAL from a Draco attribute that is not there");
    expect_rejected(with([&](json& d) { draco(d)["attributes"]["TEXCOORD_0"] = 1; }),
                    "attribute.glb", "TEXCOORD_0, an attribute the primitive does not have");
    expect_rejected(with([&](json& d) { draco(d)["bufferView"] = 7; }), "view.glb",
                    "in a buffer view that does not exist");
    expect_rejected(with([&](json& d) { d["accessors"][0]["count"] = 9; }), "count.glb",
                    "of 8 elements for an accessor of 9");
    expect_rejected(with([&](json& d) { d["accessors"][1]["type"] = "VEC2"; }), "type.glb",
                    "of 3 components for an accessor of 2");
}

// ---- meshopt --------------------------------------------------------------------------------

struct MeshoptData {
    std::vector<uint8_t> raw;  // count * stride bytes as the accessors read them
    size_t stride;
    std::string mode = "ATTRIBUTES";
    std::string filter = "NONE";
};

std::vector<uint8_t> meshopt_encoded(const MeshoptData& d) {
    const size_t count = d.raw.size() / d.stride;
    std::vector<uint32_t> indices(count);
    for (size_t i = 0; i < count; ++i)
        indices[i] = d.stride == 2 ? uint32_t(reinterpret_cast<const uint16_t*>(d.raw.data())[i])
                                   : reinterpret_cast<const uint32_t*>(d.raw.data())[i];
    std::vector<uint8_t> out;
    if (d.mode == "ATTRIBUTES") {
        out.resize(meshopt_encodeVertexBufferBound(count, d.stride));
        out.resize(
            meshopt_encodeVertexBuffer(out.data(), out.size(), d.raw.data(), count, d.stride));
    } else if (d.mode == "TRIANGLES") {
        out.resize(meshopt_encodeIndexBufferBound(count, count));
        out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), indices.data(), count));
    } else {
        out.resize(meshopt_encodeIndexSequenceBound(count, count));
        out.resize(meshopt_encodeIndexSequence(out.data(), out.size(), indices.data(), count));
    }
    EXPECT_FALSE(out.empty());
    return out;
}

// A buffer view as gltfpack writes it: the compressed bytes (`encoded`, else meshopt's encoding of
// `d`) in buffer 0, the view itself in the fallback buffer 1, which has no data.
int add_meshopt_view(GltfBuilder& b, const MeshoptData& d, bool vertex_attribute,
                     const std::vector<uint8_t>* encoded = nullptr) {
    const std::vector<uint8_t> compressed = encoded ? *encoded : meshopt_encoded(d);
    const int view = b.add_view(compressed.data(), compressed.size());
    json& buffers = b.doc()["buffers"];
    if (!buffers.is_array() || buffers.empty())
        buffers =
            json::array({json::object(),
                         {{"byteLength", 0}, {"extensions", {{kMeshopt, {{"fallback", true}}}}}}});
    const size_t at = buffers[1]["byteLength"].get<size_t>();
    buffers[1]["byteLength"] = at + ((d.raw.size() + 3) & ~size_t(3));
    json& v = b.doc()["bufferViews"][view];
    v["extensions"][kMeshopt] = {{"buffer", 0},
                                 {"byteOffset", v["byteOffset"]},
                                 {"byteLength", compressed.size()},
                                 {"byteStride", d.stride},
                                 {"count", d.raw.size() / d.stride},
                                 {"mode", d.mode},
                                 {"filter", d.filter}};
    v["buffer"] = 1;
    v["byteOffset"] = at;
    v["byteLength"] = d.raw.size();
    if (vertex_attribute) v["byteStride"] = d.stride;
    return view;
}

template <typename T>
std::vector<uint8_t> bytes_of(const std::vector<T>& values) {
    std::vector<uint8_t> out(values.size() * sizeof(T));
    std::memcpy(out.data(), values.data(), out.size());
    return out;
}

// The strip with every view meshopt-compressed without filters: lossless.
GltfBuilder meshopt_file(const Strip& s, const std::string& index_mode = "TRIANGLES") {
    GltfBuilder b;
    const size_t n = s.vertices();
    auto attribute = [&](const auto& values, int type, const char* kind, size_t stride) {
        return b.add_accessor_on_view(add_meshopt_view(b, {bytes_of(values), stride}, true), type,
                                      kind, n);
    };
    const json attributes = {{"POSITION", attribute(s.positions, kFloat, "VEC3", 12)},
                             {"NORMAL", attribute(s.normals, kFloat, "VEC3", 12)},
                             {"JOINTS_0", attribute(s.joints, kUnsignedShort, "VEC4", 8)},
                             {"WEIGHTS_0", attribute(s.weights, kFloat, "VEC4", 16)}};
    const std::vector<uint16_t> indices(s.indices.begin(), s.indices.end());
    const int index_view = add_meshopt_view(b, {bytes_of(indices), 2, index_mode}, false);
    add_skinned_node(b, b.add_mesh(attributes, b.add_accessor_on_view(index_view, kUnsignedShort,
                                                                      "SCALAR", indices.size())));
    b.use_extension(kMeshopt, true);
    return b;
}

TEST(Meshopt, AttributesTrianglesAndIndexSequencesAreLossless) {
    const Strip s = strip();
    const Primitive expected = uncompressed(s).meshes[0].primitives[0];
    for (const char* mode : {"TRIANGLES", "INDICES"}) {
        const GltfBuilder b = meshopt_file(s, mode);
        for (const auto& [bytes, name] :
             {std::pair(b.glb(), "meshopt.glb"), std::pair(b.gltf_embedded(), "meshopt.gltf")}) {
            SCOPED_TRACE(std::string(mode) + " " + name);
            const LoadResult r = load_bytes(bytes, name);
            ASSERT_TRUE(r.ok) << r.error;
            expect_same_primitive(r.scene.meshes[0].primitives[0], expected, 0.0f);
        }
    }
}

// -cf: the fallback buffer holds the uncompressed bytes, which a decoder need not read.
TEST(Meshopt, FallbackBufferWithDataIsNotNeeded) {
    const Strip s = strip();
    GltfBuilder b = meshopt_file(s);
    json& fallback = b.doc()["buffers"][1];
    const std::vector<uint8_t> garbage(fallback["byteLength"].get<size_t>(), 0x5a);
    const std::filesystem::path dir = fresh_temp_dir();
    write_bytes(dir / "fallback.bin", garbage);
    fallback["uri"] = "fallback.bin";
    const std::filesystem::path file = b.write_gltf_with_bin(dir, "meshopt");
    const LoadResult r = load_path(file);
    ASSERT_TRUE(r.ok) << r.error;
    expect_same_primitive(r.scene.meshes[0].primitives[0], uncompressed(s).meshes[0].primitives[0],
                          0.0f);
}

// Octahedral normals (8 bits), exponential positions (12-bit mantissas) and quaternion rotations
// (12 bits) in a clip, as gltfpack -cc writes them.
TEST(Meshopt, FiltersDecodeWithinTheirPrecision) {
    const Strip s = strip();
    const size_t n = s.vertices();
    GltfBuilder b;
    std::vector<float> normals4, rotations = {0, 0, 0, 1, 0, 0.382683f, 0, 0.92388f};
    for (size_t v = 0; v < n; ++v)
        normals4.insert(normals4.end(),
                        {s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2], 0});
    auto filtered = [](size_t count, size_t stride, auto encode) {
        std::vector<uint8_t> out(count * stride);
        encode(out.data());
        return out;
    };
    const auto normals =
        filtered(n, 4, [&](void* out) { meshopt_encodeFilterOct(out, n, 4, 8, normals4.data()); });
    const auto positions = filtered(
        n, 12, [&](void* out) { meshopt_encodeFilterExp(out, n, 12, 12, s.positions.data()); });
    const auto quats = filtered(
        2, 8, [&](void* out) { meshopt_encodeFilterQuat(out, 2, 8, 12, rotations.data()); });
    const json attributes = {
        {"POSITION", b.add_accessor_on_view(
                         add_meshopt_view(b, {positions, 12, "ATTRIBUTES", "EXPONENTIAL"}, true),
                         kFloat, "VEC3", n)},
        {"NORMAL",
         b.add_accessor_on_view(add_meshopt_view(b, {normals, 4, "ATTRIBUTES", "OCTAHEDRAL"}, true),
                                kByte, "VEC3", n, 0, true)}};
    const int mesh = b.add_mesh(attributes);
    const int node = b.add_node({{"mesh", mesh}});
    const int times = b.add_accessor(std::vector<float>{0, 1}, "SCALAR");
    const int values =
        b.add_accessor_on_view(add_meshopt_view(b, {quats, 8, "ATTRIBUTES", "QUATERNION"}, false),
                               kShort, "VEC4", 2, 0, true);
    b.add_channel(0, node, "rotation", times, values);
    b.use_extension(kMeshopt, true);
    b.use_extension("KHR_mesh_quantization", true);
    const LoadResult r = load_bytes(b.glb());
    ASSERT_TRUE(r.ok) << r.error;
    const Primitive& p = r.scene.meshes[0].primitives[0];
    ASSERT_EQ(p.positions.size(), n);
    for (size_t v = 0; v < n; ++v) {
        const glm::vec3 position(s.positions[3 * v], s.positions[3 * v + 1],
                                 s.positions[3 * v + 2]);
        const glm::vec3 normal(s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2]);
        EXPECT_TRUE(is_near(p.positions[v], position, 2 * 1.5f / 4096.0f)) << v;
        EXPECT_TRUE(is_near(p.normals[v], normal, 2.0f / 127.0f)) << v;
    }
    ASSERT_EQ(r.scene.clips.size(), 1u);
    const std::vector<float>& keys = r.scene.clips[0].channels[0].values;
    ASSERT_EQ(keys.size(), rotations.size());
    for (size_t i = 0; i < keys.size(); ++i) EXPECT_NEAR(keys[i], rotations[i], 1e-3f) << i;
}

// The stream's byteLength cut short, for the positions' view (attributes) and the indices'.
TEST(Meshopt, EveryTruncationIsRejected) {
    const Strip s = strip();
    for (const int view : {0, 4}) {
        const size_t length = meshopt_file(s)
                                  .doc()["bufferViews"][view]["extensions"][kMeshopt]["byteLength"]
                                  .get<size_t>();
        for (size_t size = 0; size < length; ++size) {
            SCOPED_TRACE(std::to_string(view) + ": " + std::to_string(size));
            GltfBuilder b = meshopt_file(s);
            b.doc()["bufferViews"][view]["extensions"][kMeshopt]["byteLength"] = size;
            expect_rejected(b.glb(), "cut.glb", kMeshopt);
        }
    }
}

TEST(Meshopt, CorruptDataNeverCrashes) {
    for (const char* mode : {"TRIANGLES", "INDICES"}) {
        SCOPED_TRACE(mode);
        expect_corruption_never_crashes(meshopt_file(strip(), mode).glb());
    }
}

TEST(Meshopt, InconsistentViewsAreNamed) {
    const Strip s = strip();
    auto with = [&](auto change) {
        GltfBuilder b = meshopt_file(s);
        change(b.doc()["bufferViews"][0]);
        return b.glb();
    };
    auto ext = [](json& view) -> json& { return view["extensions"][kMeshopt]; };
    expect_rejected(with([&](json& v) { ext(v)["count"] = 1 << 20; }), "count.glb",
                    "too short for its count of 1048576");
    expect_rejected(with([&](json& v) { ext(v)["mode"] = "SPLINES"; }), "mode.glb",
                    "of an unknown mode 'SPLINES'");
    expect_rejected(with([&](json& v) { ext(v)["filter"] = "QUATERNION"; }), "filter.glb",
                    "whose byteStride 12 does not suit ATTRIBUTES with filter QUATERNION");
    expect_rejected(with([&](json& v) { ext(v)["byteOffset"] = 1 << 20; }), "offset.glb",
                    "past the end of its buffer");
    expect_rejected(with([&](json& v) { ext(v)["buffer"] = 5; }), "buffer.glb",
                    "in a buffer that does not exist");
    expect_rejected(with([&](json& v) { v["byteLength"] = 100; }), "length.glb",
                    "whose count times byteStride is not the view's byteLength");
    expect_rejected(with([&](json& v) { ext(v).erase("byteStride"); }), "stride.glb",
                    "without byteStride");
}

// gltfpack -ce khr writes KHR_meshopt_compression, whose fallback buffer tinygltf cannot read:
// the extension is still what the message names.
TEST(Meshopt, UnsupportedCompressionIsNamedWhereTinygltfCannotReadTheFile) {
    GltfBuilder b = meshopt_file(strip());
    std::string text = b.doc().dump();
    for (size_t at = text.find(kMeshopt); at != std::string::npos; at = text.find(kMeshopt, at))
        text.replace(at, std::strlen(kMeshopt), "KHR_meshopt_compression");
    b.doc() = json::parse(text);
    b.doc()["buffers"][1]["byteLength"] = 1 << 20;  // larger than the BIN chunk
    expect_rejected(b.glb(), "khr.glb", "requires the glTF extension KHR_meshopt_compression");
}

}  // namespace
}  // namespace sweepskin::test
