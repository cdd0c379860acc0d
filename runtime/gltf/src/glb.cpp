#include "glb.h"

#include <algorithm>
#include <cstring>

#include "accessor.h"

namespace sweepskin::gltf {
namespace {

constexpr size_t kHeaderSize = 12, kChunkHeaderSize = 8;

uint32_t little_endian_u32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

void append_u32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

}  // namespace

bool is_glb(const std::vector<uint8_t>& bytes) {
    return bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
}

void check_glb_chunks(const std::vector<uint8_t>& bytes) {
    if (bytes.size() < kHeaderSize + kChunkHeaderSize) return;  // tinygltf rejects it
    const uint64_t end = std::min<uint64_t>(little_endian_u32(&bytes[8]), bytes.size());
    const uint64_t bin_chunk = kHeaderSize + kChunkHeaderSize + little_endian_u32(&bytes[12]);
    if (bin_chunk + kChunkHeaderSize > end) return;  // no BIN chunk, or too short for tinygltf
    if (bin_chunk + kChunkHeaderSize + little_endian_u32(&bytes[bin_chunk]) > end)
        throw LoadError("is a GLB whose binary chunk runs past the end of the file");
}

std::string_view json_text(const std::vector<uint8_t>& bytes) {
    const auto* text = reinterpret_cast<const char*>(bytes.data());
    if (!is_glb(bytes)) return {text, bytes.size()};
    if (bytes.size() < kHeaderSize + kChunkHeaderSize) return {};
    const uint64_t length = little_endian_u32(&bytes[12]);
    if (length > bytes.size() - kHeaderSize - kChunkHeaderSize) return {};
    return {text + kHeaderSize + kChunkHeaderSize, size_t(length)};
}

std::vector<uint8_t> with_json_text(const std::vector<uint8_t>& bytes, const std::string& json) {
    if (!is_glb(bytes)) return {json.begin(), json.end()};
    const size_t old_end = kHeaderSize + kChunkHeaderSize + json_text(bytes).size();
    // Chunks are 4-byte aligned; the JSON chunk is padded with spaces (§4.4.3.1).
    const size_t padded = (json.size() + 3) & ~size_t(3);
    const size_t rest = bytes.size() - old_end;
    std::vector<uint8_t> out;
    out.reserve(kHeaderSize + kChunkHeaderSize + padded + rest);
    out.insert(out.end(), bytes.begin(), bytes.begin() + 8);  // magic and version
    append_u32(out, uint32_t(kHeaderSize + kChunkHeaderSize + padded + rest));
    append_u32(out, uint32_t(padded));
    out.insert(out.end(), bytes.begin() + 16, bytes.begin() + 20);  // chunk type JSON
    out.insert(out.end(), json.begin(), json.end());
    out.resize(kHeaderSize + kChunkHeaderSize + padded, ' ');
    out.insert(out.end(), bytes.end() - std::ptrdiff_t(rest), bytes.end());
    return out;
}

}  // namespace sweepskin::gltf
