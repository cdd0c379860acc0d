// Reading glTF accessors into flat arrays: strides, normalized integers and sparse substitution
// (tinygltf 2.7 parses sparse accessors but leaves applying them to the caller).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace sweepskin::gltf {

// Thrown inside the loader only; load() turns it into its error sentence.
struct LoadError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A library's first complaint as a clause of the loader's one-sentence message: tinygltf's and
// Draco's messages end in periods or newlines and may hold several sentences.
std::string as_clause(const std::string& message);

// Components of the accessor's type (SCALAR 1, VEC3 3, MAT4 16, ...).
int component_count(const tinygltf::Accessor& accessor);

// count * components floats. Normalized integers map to [0,1] or [-1,1] as the spec says;
// other integers convert to their value (KHR_mesh_quantization).
std::vector<float> read_floats(const tinygltf::Model& model, int accessor_index, const char* what);
// count * components unsigned integers (indices, joints). Rejects float accessors.
std::vector<uint32_t> read_uints(const tinygltf::Model& model, int accessor_index,
                                 const char* what);

}  // namespace sweepskin::gltf
