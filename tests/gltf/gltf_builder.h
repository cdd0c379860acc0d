// Test-only construction of small glTF files in memory: a JSON document plus one binary buffer,
// emitted as .glb bytes, as .gltf with the buffer in a base64 data URI, or as .gltf + .bin on
// disk. Also the few helpers every loader test needs: load, compare, deform an instance.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "sweepskin/scene.h"

namespace sweepskin::test {

// glTF componentType codes (spec §3.6.2.2).
enum ComponentType : int {
    kByte = 5120,
    kUnsignedByte = 5121,
    kShort = 5122,
    kUnsignedShort = 5123,
    kUnsignedInt = 5125,
    kFloat = 5126,
};

template <typename T>
constexpr int component_type_of() {
    if constexpr (std::is_same_v<T, int8_t>)
        return kByte;
    else if constexpr (std::is_same_v<T, uint8_t>)
        return kUnsignedByte;
    else if constexpr (std::is_same_v<T, int16_t>)
        return kShort;
    else if constexpr (std::is_same_v<T, uint16_t>)
        return kUnsignedShort;
    else if constexpr (std::is_same_v<T, uint32_t>)
        return kUnsignedInt;
    else {
        static_assert(std::is_same_v<T, float>, "not a glTF component type");
        return kFloat;
    }
}

// Components per element of an accessor type name ("SCALAR" 1 ... "MAT4" 16).
size_t components_of(const std::string& type);

class GltfBuilder {
  public:
    GltfBuilder();

    // The document, for anything the helpers below do not cover. Buffer 0 is the builder's own;
    // buffers after it in doc()["buffers"] stay as written (placeholders, external data).
    nlohmann::json& doc() { return doc_; }
    const std::vector<uint8_t>& binary() const { return binary_; }

    // Appends `item` to the top-level array `array` ("nodes", "meshes", ...); returns its index.
    int add(const std::string& array, nlohmann::json item);
    int add_node(nlohmann::json node) { return add("nodes", std::move(node)); }

    // Appends bytes to the buffer, 4-byte aligned, as a new buffer view; returns its index.
    int add_view(const void* bytes, size_t size, size_t byte_stride = 0);
    template <typename T>
    int add_view(const std::vector<T>& values, size_t byte_stride = 0) {
        return add_view(values.data(), values.size() * sizeof(T), byte_stride);
    }

    // An accessor over an existing buffer view (interleaved data, deliberate overruns).
    int add_accessor_on_view(int view, int component_type, const std::string& type, size_t count,
                             size_t byte_offset = 0, bool normalized = false);

    // A tightly packed accessor holding `values` (whole elements of `type`) in a view of its own.
    template <typename T>
    int add_accessor(const std::vector<T>& values, const std::string& type,
                     bool normalized = false) {
        const size_t count = values.size() / components_of(type);
        return add_accessor_on_view(add_view(values), component_type_of<T>(), type, count, 0,
                                    normalized);
    }

    // A sparse accessor of `count` elements: `base` (or zeros when `base` is empty, which leaves
    // out the bufferView) with the elements at `indices` replaced by `values`.
    template <typename T>
    int add_sparse_accessor(const std::vector<T>& base, size_t count, const std::string& type,
                            const std::vector<uint16_t>& indices, const std::vector<T>& values,
                            bool normalized = false) {
        const int base_view = base.empty() ? -1 : add_view(base);
        return add_sparse(base_view, count, component_type_of<T>(), type, normalized,
                          add_view(indices), indices.size(), add_view(values));
    }

    // A mesh of one primitive with these attributes ({"POSITION", accessor}, ...), optional
    // indices and primitive mode; returns the mesh index.
    int add_mesh(const nlohmann::json& attributes, int indices = -1, int mode = -1);
    // A skin over these nodes, with identity inverse bind matrices when `inverse_binds` < 0.
    int add_skin(const std::vector<int>& joints, int inverse_binds = -1);
    // A channel of animation `animation` (created when new) driven by a sampler of its own.
    void add_channel(int animation, int node, const std::string& path, int input, int output,
                     const std::string& interpolation = "LINEAR");

    // Adds `name` to extensionsUsed and, when `required`, to extensionsRequired.
    void use_extension(const std::string& name, bool required);

    std::vector<uint8_t> glb() const;
    std::vector<uint8_t> gltf_embedded() const;
    // Writes `stem`.gltf and `stem`.bin into `dir`; returns the path of the .gltf.
    std::filesystem::path write_gltf_with_bin(const std::filesystem::path& dir,
                                              const std::string& stem) const;

  private:
    int add_sparse(int base_view, size_t count, int component_type, const std::string& type,
                   bool normalized, int indices_view, size_t sparse_count, int values_view);
    // The document with its one buffer described (uri empty: the GLB's BIN chunk).
    std::string json_text(const std::string& buffer_uri) const;

    nlohmann::json doc_;
    std::vector<uint8_t> binary_;
};

// glTF's JSON and accessor layouts of GLM values: quaternions x y z w, matrices column-major.
nlohmann::json json_of(const glm::vec3& v);
nlohmann::json json_of(const glm::quat& q);
nlohmann::json json_of(const glm::mat4& m);
std::vector<float> flatten(const std::vector<glm::vec3>& values);
std::vector<float> flatten(const std::vector<glm::quat>& values);
std::vector<float> flatten(const std::vector<glm::mat4>& values);

// The triangle (0,0,0), (1,0,0), (0,1,0), counter-clockwise seen from +z.
inline const std::vector<float> kTrianglePositions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
// A mesh of that triangle (POSITION only, no indices) on a new root node; returns the node.
int add_triangle_node(GltfBuilder& b, nlohmann::json node = nlohmann::json::object());

// A fresh, empty directory under the test temp dir, unique to the running test.
std::filesystem::path fresh_temp_dir();

void write_bytes(const std::filesystem::path& path, const std::vector<uint8_t>& bytes);

struct LoadResult {
    bool ok = false;
    Scene scene;
    std::string error;
    std::vector<std::string> warnings;
};

LoadResult load_bytes(const std::vector<uint8_t>& bytes, const std::string& name = "synthetic.glb",
                      const std::string& base_dir = ".");
LoadResult load_path(const std::filesystem::path& path);

// Passes when `error` is one sentence that starts with "`name`: " (what load() promises).
testing::AssertionResult is_one_sentence_naming(const std::string& error, const std::string& name);

// Component-wise comparisons within `tolerance`, printing both values on failure.
testing::AssertionResult is_near(const glm::vec3& actual, const glm::vec3& expected,
                                 float tolerance = 1e-5f);
testing::AssertionResult is_near(const glm::quat& actual, const glm::quat& expected,
                                 float tolerance = 1e-5f);
testing::AssertionResult is_near(const glm::mat4& actual, const glm::mat4& expected,
                                 float tolerance = 1e-5f);

// World-space positions and normals of one instance's primitive under `pose`.
struct Deformed {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
};
Deformed deform(const Scene& scene, const ScenePose& pose, size_t instance, size_t primitive = 0);

}  // namespace sweepskin::test
