#include "gltf_builder.h"

#include <cmath>
#include <fstream>

#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/string_cast.hpp>

#include <gtest/gtest.h>

#include "sweepskin/gltf/load.h"

namespace sweepskin::test {
namespace {

std::string base64(const std::vector<uint8_t>& bytes) {
    static const char alphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const size_t left = bytes.size() - i;
        const uint32_t chunk = uint32_t(bytes[i]) << 16 |
                               (left > 1 ? uint32_t(bytes[i + 1]) << 8 : 0) |
                               (left > 2 ? uint32_t(bytes[i + 2]) : 0);
        out += alphabet[chunk >> 18 & 63];
        out += alphabet[chunk >> 12 & 63];
        out += left > 1 ? alphabet[chunk >> 6 & 63] : '=';
        out += left > 2 ? alphabet[chunk & 63] : '=';
    }
    return out;
}

void append_u32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

std::vector<uint8_t> as_bytes(const std::string& text) {
    return {text.begin(), text.end()};
}

float* as_floats(std::vector<glm::vec3>& v) {
    return reinterpret_cast<float*>(v.data());
}

}  // namespace

size_t components_of(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4" || type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    ADD_FAILURE() << "unknown accessor type " << type;
    return 1;
}

GltfBuilder::GltfBuilder() {
    doc_["asset"] = {{"version", "2.0"}, {"generator", "sweepskin tests"}};
}

int GltfBuilder::add(const std::string& array, nlohmann::json item) {
    nlohmann::json& list = doc_[array];
    list.push_back(std::move(item));
    return static_cast<int>(list.size() - 1);
}

int GltfBuilder::add_view(const void* bytes, size_t size, size_t byte_stride) {
    binary_.resize((binary_.size() + 3) & ~size_t(3), 0);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", binary_.size()}, {"byteLength", size}};
    if (byte_stride) view["byteStride"] = byte_stride;
    const auto* first = static_cast<const uint8_t*>(bytes);
    binary_.insert(binary_.end(), first, first + size);
    return add("bufferViews", std::move(view));
}

int GltfBuilder::add_accessor_on_view(int view, int component_type, const std::string& type,
                                      size_t count, size_t byte_offset, bool normalized) {
    nlohmann::json accessor = {{"componentType", component_type}, {"type", type}, {"count", count}};
    if (view >= 0) accessor["bufferView"] = view;
    if (byte_offset) accessor["byteOffset"] = byte_offset;
    if (normalized) accessor["normalized"] = true;
    return add("accessors", std::move(accessor));
}

int GltfBuilder::add_sparse(int base_view, size_t count, int component_type,
                            const std::string& type, bool normalized, int indices_view,
                            size_t sparse_count, int values_view) {
    const int index = add_accessor_on_view(base_view, component_type, type, count, 0, normalized);
    doc_["accessors"][index]["sparse"] = {
        {"count", sparse_count},
        {"indices", {{"bufferView", indices_view}, {"componentType", kUnsignedShort}}},
        {"values", {{"bufferView", values_view}}}};
    return index;
}

int GltfBuilder::add_mesh(const nlohmann::json& attributes, int indices, int mode) {
    nlohmann::json primitive = {{"attributes", attributes}};
    if (indices >= 0) primitive["indices"] = indices;
    if (mode >= 0) primitive["mode"] = mode;
    return add("meshes", {{"primitives", nlohmann::json::array({primitive})}});
}

int GltfBuilder::add_skin(const std::vector<int>& joints, int inverse_binds) {
    nlohmann::json skin = {{"joints", joints}};
    if (inverse_binds >= 0) skin["inverseBindMatrices"] = inverse_binds;
    return add("skins", std::move(skin));
}

void GltfBuilder::add_channel(int animation, int node, const std::string& path, int input,
                              int output, const std::string& interpolation) {
    nlohmann::json& animations = doc_["animations"];
    while (animations.size() <= size_t(animation))
        animations.push_back(
            {{"channels", nlohmann::json::array()}, {"samplers", nlohmann::json::array()}});
    nlohmann::json& anim = animations[animation];
    nlohmann::json target = {{"path", path}};
    if (node >= 0) target["node"] = node;
    anim["channels"].push_back({{"sampler", anim["samplers"].size()}, {"target", target}});
    anim["samplers"].push_back(
        {{"input", input}, {"output", output}, {"interpolation", interpolation}});
}

void GltfBuilder::use_extension(const std::string& name, bool required) {
    doc_["extensionsUsed"].push_back(name);
    if (required) doc_["extensionsRequired"].push_back(name);
}

std::string GltfBuilder::json_text(const std::string& buffer_uri) const {
    nlohmann::json doc = doc_;
    if (!binary_.empty()) {
        nlohmann::json buffer = {{"byteLength", binary_.size()}};
        if (!buffer_uri.empty()) buffer["uri"] = buffer_uri;
        if (!doc["buffers"].is_array() || doc["buffers"].empty())
            doc["buffers"] = nlohmann::json::array({buffer});
        else
            doc["buffers"][0] = buffer;
    }
    return doc.dump();
}

std::vector<uint8_t> GltfBuilder::glb() const {
    std::string json = json_text("");
    json.resize((json.size() + 3) & ~size_t(3), ' ');
    std::vector<uint8_t> bin = binary_;
    bin.resize((bin.size() + 3) & ~size_t(3), 0);
    const size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
    std::vector<uint8_t> out;
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    append_u32(out, 2);
    append_u32(out, static_cast<uint32_t>(total));
    append_u32(out, static_cast<uint32_t>(json.size()));
    out.insert(out.end(), {'J', 'S', 'O', 'N'});
    out.insert(out.end(), json.begin(), json.end());
    if (!bin.empty()) {
        append_u32(out, static_cast<uint32_t>(bin.size()));
        out.insert(out.end(), {'B', 'I', 'N', '\0'});
        out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
}

std::vector<uint8_t> GltfBuilder::gltf_embedded() const {
    return as_bytes(json_text("data:application/octet-stream;base64," + base64(binary_)));
}

std::filesystem::path GltfBuilder::write_gltf_with_bin(const std::filesystem::path& dir,
                                                       const std::string& stem) const {
    write_bytes(dir / (stem + ".bin"), binary_);
    const std::filesystem::path gltf = dir / (stem + ".gltf");
    write_bytes(gltf, as_bytes(json_text(stem + ".bin")));
    return gltf;
}

nlohmann::json json_of(const glm::vec3& v) {
    return {v.x, v.y, v.z};
}
nlohmann::json json_of(const glm::quat& q) {
    return {q.x, q.y, q.z, q.w};
}
nlohmann::json json_of(const glm::mat4& m) {
    return flatten(std::vector<glm::mat4>{m});
}

std::vector<float> flatten(const std::vector<glm::vec3>& values) {
    std::vector<float> out;
    for (const glm::vec3& v : values) out.insert(out.end(), {v.x, v.y, v.z});
    return out;
}

std::vector<float> flatten(const std::vector<glm::quat>& values) {
    std::vector<float> out;
    for (const glm::quat& q : values) out.insert(out.end(), {q.x, q.y, q.z, q.w});
    return out;
}

std::vector<float> flatten(const std::vector<glm::mat4>& values) {
    std::vector<float> out;
    for (const glm::mat4& m : values)
        for (int column = 0; column < 4; ++column)
            for (int row = 0; row < 4; ++row) out.push_back(m[column][row]);
    return out;
}

int add_triangle_node(GltfBuilder& b, nlohmann::json node) {
    node["mesh"] = b.add_mesh({{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")}});
    return b.add_node(std::move(node));
}

std::filesystem::path fresh_temp_dir() {
    const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        std::string("sweepskin_gltf_") + info->test_suite_name() + "_" + info->name();
    for (char& c : name)
        if (c == '/') c = '_';  // parameterized test names
    const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

void write_bytes(const std::filesystem::path& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good()) << "cannot write " << path;
}

testing::AssertionResult is_one_sentence_naming(const std::string& error, const std::string& name) {
    const std::string prefix = name + ": ";
    if (error.compare(0, prefix.size(), prefix) != 0)
        return testing::AssertionFailure()
               << "'" << error << "' does not start with '" << prefix << "'";
    const std::string body = error.substr(prefix.size());
    if (body.size() < 2 || body.back() != '.')
        return testing::AssertionFailure() << "'" << error << "' does not end a sentence";
    if (body.find(". ") != std::string::npos)
        return testing::AssertionFailure() << "'" << error << "' holds more than one sentence";
    for (const char c : body)
        if (static_cast<unsigned char>(c) < 0x20)
            return testing::AssertionFailure() << "'" << error << "' holds a control character";
    return testing::AssertionSuccess();
}

namespace {

template <typename Value, size_t kFloats>
testing::AssertionResult floats_near(const Value& actual, const Value& expected, float tolerance) {
    const float* a = reinterpret_cast<const float*>(&actual);
    const float* e = reinterpret_cast<const float*>(&expected);
    for (size_t i = 0; i < kFloats; ++i)
        if (!(std::abs(a[i] - e[i]) <= tolerance))
            return testing::AssertionFailure()
                   << glm::to_string(actual) << " differs from " << glm::to_string(expected)
                   << " by more than " << tolerance;
    return testing::AssertionSuccess();
}

}  // namespace

testing::AssertionResult is_near(const glm::vec3& actual, const glm::vec3& expected,
                                 float tolerance) {
    return floats_near<glm::vec3, 3>(actual, expected, tolerance);
}
testing::AssertionResult is_near(const glm::quat& actual, const glm::quat& expected,
                                 float tolerance) {
    return floats_near<glm::quat, 4>(actual, expected, tolerance);
}
testing::AssertionResult is_near(const glm::mat4& actual, const glm::mat4& expected,
                                 float tolerance) {
    return floats_near<glm::mat4, 16>(actual, expected, tolerance);
}

LoadResult load_bytes(const std::vector<uint8_t>& bytes, const std::string& name,
                      const std::string& base_dir) {
    LoadResult r;
    r.ok = gltf::load_from_memory(bytes, name, base_dir, &r.scene, &r.error, &r.warnings);
    return r;
}

LoadResult load_path(const std::filesystem::path& path) {
    LoadResult r;
    r.ok = gltf::load(path.string(), &r.scene, &r.error, &r.warnings);
    return r;
}

Deformed deform(const Scene& scene, const ScenePose& pose, size_t instance, size_t primitive) {
    const Primitive& prim =
        scene.meshes.at(scene.instances.at(instance).mesh).primitives.at(primitive);
    const size_t n = prim.positions.size();
    Deformed out{std::vector<glm::vec3>(n), std::vector<glm::vec3>(n)};
    EXPECT_TRUE(deform_primitive(scene, pose, instance, primitive,
                                 {as_floats(out.positions), sizeof(glm::vec3)},
                                 {as_floats(out.normals), sizeof(glm::vec3)}))
        << "instance " << instance << " primitive " << primitive;
    return out;
}

}  // namespace sweepskin::test
