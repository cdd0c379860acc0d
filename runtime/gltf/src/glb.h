// The GLB container (glTF 2.0 §4.4): a 12-byte header, a JSON chunk, an optional BIN chunk.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sweepskin::gltf {

// True when the bytes start with GLB's magic; anything else is taken for .gltf JSON text.
bool is_glb(const std::vector<uint8_t>& bytes);

// tinygltf 2.7 checks the BIN chunk's length against the file without counting the chunk's own
// 8-byte header, so a chunk claiming up to 8 bytes too many is read past the end of the data:
// throws LoadError for such a file.
void check_glb_chunks(const std::vector<uint8_t>& bytes);

// The JSON text: a GLB's first chunk or a .gltf's whole file. Empty when a GLB is too short to
// hold the chunk it announces (tinygltf names that problem).
std::string_view json_text(const std::vector<uint8_t>& bytes);

// The same file with its JSON text replaced (a GLB keeps its BIN chunk).
std::vector<uint8_t> with_json_text(const std::vector<uint8_t>& bytes, const std::string& json);

}  // namespace sweepskin::gltf
