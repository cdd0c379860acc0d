// SWEEPSKIN_ellipsoidal_sweep (docs/gltf_extension.md): writing it into a .glb and reading it
// back against the scene the loader builds from the same file.
#include "sweepskin/gltf/sweep_extension.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>

#include <zlib.h>
#include <nlohmann/json.hpp>

#include "glb.h"
#include "sweep_extension_reader.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::gltf {
namespace {

using nlohmann::ordered_json;

// A mesh primitive as the runtime numbers its vertices: instances in the loader's node order,
// each instance's primitives in their glTF order, and what the primitive held when bound.
struct BoundPrimitive {
    int64_t node = 0, mesh = 0, primitive = 0;  // glTF indices
    uint64_t vertices = 0, indices = 0;
    uint32_t hash = 0;  // CRC-32 of the positions (float xyz) then the triangle indices (u32)

    bool operator==(const BoundPrimitive& o) const {
        return node == o.node && mesh == o.mesh && primitive == o.primitive &&
               vertices == o.vertices && indices == o.indices && hash == o.hash;
    }
};

// What the sweep's indices refer to: the glTF node of each skeleton entry (its joints) and the
// vertex ranges (its bound vertices and layers).
struct Fingerprint {
    std::vector<int64_t> nodes;
    std::vector<BoundPrimitive> primitives;
};

uint32_t crc_of(uint32_t crc, const void* data, size_t bytes) {
    return uint32_t(crc32(crc, static_cast<const Bytef*>(data), uInt(bytes)));
}

Fingerprint fingerprint_of(const Scene& scene) {
    Fingerprint f;
    f.nodes.assign(scene.source_nodes.begin(), scene.source_nodes.end());
    for (const MeshInstance& inst : scene.instances) {
        const Mesh& mesh = scene.meshes[inst.mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const Primitive& prim = mesh.primitives[p];
            BoundPrimitive b;
            b.node = scene.source_nodes[inst.node], b.mesh = inst.mesh, b.primitive = int64_t(p);
            b.vertices = prim.positions.size(), b.indices = prim.indices.size();
            b.hash = crc_of(crc_of(0, prim.positions.data(), prim.positions.size() * 12),
                            prim.indices.data(), prim.indices.size() * 4);
            f.primitives.push_back(b);
        }
    }
    return f;
}

ordered_json to_json(const Fingerprint& f, size_t buffer_view) {
    ordered_json primitives = ordered_json::array();
    for (const BoundPrimitive& b : f.primitives)
        primitives.push_back({{"node", b.node},
                              {"mesh", b.mesh},
                              {"primitive", b.primitive},
                              {"vertices", b.vertices},
                              {"indices", b.indices},
                              {"hash", b.hash}});
    return {{"version", kSweepExtensionVersion},
            {"bufferView", buffer_view},
            {"nodes", f.nodes},
            {"primitives", primitives}};
}

// ---- the GLB container ----------------------------------------------------------------------

constexpr size_t kHeaderSize = 12, kChunkHeaderSize = 8;
constexpr uint32_t kBinChunk = 0x004E4942;  // "BIN\0"

uint32_t u32_at(const std::vector<uint8_t>& b, size_t at) {
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
           uint32_t(b[at + 3]) << 24;
}
void append_u32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
size_t aligned4(size_t n) {
    return (n + 3) & ~size_t(3);
}

struct GlbParts {
    std::string_view json;
    size_t bin_at = 0, bin_size = 0;  // the BIN chunk's data; size 0 without one
    size_t rest_at = 0;               // chunks after it, kept as they are
};

// Splits a GLB the loader has read already (so its chunk lengths are consistent); false when
// it has no BIN chunk.
bool split_glb(const std::vector<uint8_t>& glb, GlbParts* parts) {
    parts->json = json_text(glb);
    const size_t bin = kHeaderSize + kChunkHeaderSize + parts->json.size();
    const size_t end = std::min<size_t>(u32_at(glb, 8), glb.size());
    if (bin + kChunkHeaderSize > end || u32_at(glb, bin + 4) != kBinChunk) return false;
    parts->bin_at = bin + kChunkHeaderSize;
    parts->bin_size = std::min<size_t>(u32_at(glb, bin), end - parts->bin_at);
    parts->rest_at = parts->bin_at + parts->bin_size;
    return true;
}

std::vector<uint8_t> join_glb(const std::string& json, const std::vector<uint8_t>& bin,
                              const uint8_t* rest, size_t rest_size) {
    const size_t json_chunk = aligned4(json.size()), bin_chunk = aligned4(bin.size());
    std::vector<uint8_t> out;
    out.reserve(kHeaderSize + 2 * kChunkHeaderSize + json_chunk + bin_chunk + rest_size);
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    append_u32(out, 2);
    append_u32(out,
               uint32_t(kHeaderSize + 2 * kChunkHeaderSize + json_chunk + bin_chunk + rest_size));
    append_u32(out, uint32_t(json_chunk));
    out.insert(out.end(), {'J', 'S', 'O', 'N'});
    out.insert(out.end(), json.begin(), json.end());
    out.resize(out.size() + json_chunk - json.size(), ' ');  // JSON pads with spaces (§4.4.3.1)
    append_u32(out, uint32_t(bin_chunk));
    append_u32(out, kBinChunk);
    out.insert(out.end(), bin.begin(), bin.end());
    out.resize(out.size() + bin_chunk - bin.size(), 0);
    out.insert(out.end(), rest, rest + rest_size);
    return out;
}

struct WriteError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Buffer 0's bytes without an extension already there, whose buffer view is then dropped: only
// the binary chunk's last view can go without renumbering the others.
std::vector<uint8_t> without_old_sweep(ordered_json& doc, const uint8_t* bin, size_t bin_size) {
    ordered_json& buffer = doc["buffers"][0];
    size_t length = buffer.value("byteLength", size_t(0));
    if (length > bin_size) throw WriteError("has a buffer 0 longer than its binary chunk");
    auto extensions = doc.find("extensions");
    if (extensions != doc.end() && extensions->is_object() &&
        extensions->contains(kSweepExtension)) {
        ordered_json& views = doc["bufferViews"];
        const ordered_json& old = (*extensions)[kSweepExtension];
        const ordered_json* view = old.is_object() && old.contains("bufferView") &&
                                           old["bufferView"].is_number_unsigned() &&
                                           old["bufferView"].get<size_t>() + 1 == views.size()
                                       ? &views.back()
                                       : nullptr;
        if (!view || view->value("buffer", -1) != 0 ||
            view->value("byteOffset", size_t(0)) + view->value("byteLength", size_t(0)) != length)
            throw WriteError(std::string("already carries ") + kSweepExtension +
                             " in a buffer view other than its binary chunk's last, which cannot "
                             "be replaced; bake from the file without it");
        length = view->value("byteOffset", size_t(0));
        views.erase(views.size() - 1);
        extensions->erase(kSweepExtension);
        if (extensions->empty()) doc.erase("extensions");
    }
    return std::vector<uint8_t>(bin, bin + length);
}

void write_extension(const std::vector<uint8_t>& glb, const SweepAsset& asset,
                     const Fingerprint& bound, std::vector<uint8_t>* out) {
    GlbParts parts;
    if (!split_glb(glb, &parts)) throw WriteError("has no binary chunk to carry the sweep");
    ordered_json doc = ordered_json::parse(parts.json.begin(), parts.json.end());
    if (!doc.contains("buffers") || !doc["buffers"].is_array() || doc["buffers"].empty() ||
        doc["buffers"][0].contains("uri"))
        throw WriteError("has no buffer stored in its binary chunk to carry the sweep");
    std::vector<uint8_t> bin = without_old_sweep(doc, glb.data() + parts.bin_at, parts.bin_size);
    const std::vector<uint8_t> payload = serialize_sweep(asset);
    const size_t offset = aligned4(bin.size());
    bin.resize(offset, 0);
    bin.insert(bin.end(), payload.begin(), payload.end());
    if (bin.size() > 0xffffffffu - 1024 - parts.json.size())
        throw WriteError("would grow past the 4 GiB a .glb can hold");

    if (!doc.contains("bufferViews")) doc["bufferViews"] = ordered_json::array();
    ordered_json& views = doc["bufferViews"];
    views.push_back({{"buffer", 0},
                     {"byteOffset", offset},
                     {"byteLength", payload.size()},
                     {"name", kSweepExtension}});
    doc["buffers"][0]["byteLength"] = bin.size();
    ordered_json& used = doc["extensionsUsed"];
    if (!used.is_array()) used = ordered_json::array();
    if (std::find(used.begin(), used.end(), kSweepExtension) == used.end())
        used.push_back(kSweepExtension);
    doc["extensions"][kSweepExtension] = to_json(bound, views.size() - 1);
    *out = join_glb(doc.dump(), bin, glb.data() + parts.rest_at, glb.size() - parts.rest_at);
}

// ---- reading --------------------------------------------------------------------------------

struct ReadError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

const std::string kWhat = std::string("its ") + kSweepExtension + " extension";

// A whole number of at least 0 under `key` of the extension, or of its element `element`.
template <typename T>
T field(const nlohmann::json& object, const char* key, const char* element = nullptr) {
    const std::string owner = element ? kWhat + " has " + element + " whose" : kWhat + "'s";
    const auto it = object.find(key);
    if (it == object.end() || !it->is_number_unsigned())
        throw ReadError(owner + " \"" + key + "\" is missing or not a whole number from 0");
    const uint64_t v = it->get<uint64_t>();
    if (v > uint64_t(std::numeric_limits<T>::max()))
        throw ReadError(owner + " \"" + key + "\" is too large");
    return T(v);
}

Fingerprint parse_fingerprint(const nlohmann::json& ext) {
    Fingerprint f;
    const auto nodes = ext.find("nodes"), primitives = ext.find("primitives");
    if (nodes == ext.end() || !nodes->is_array() || primitives == ext.end() ||
        !primitives->is_array())
        throw ReadError(kWhat + " has no \"nodes\" or \"primitives\" array");
    for (const nlohmann::json& n : *nodes) {
        if (!n.is_number_unsigned() || n.get<uint64_t>() > uint64_t(INT32_MAX))
            throw ReadError(kWhat + " has a node that is not a node index");
        f.nodes.push_back(n.get<int64_t>());
    }
    for (const nlohmann::json& p : *primitives) {
        if (!p.is_object()) throw ReadError(kWhat + " has a primitive that is not an object");
        BoundPrimitive b;
        b.node = field<int32_t>(p, "node", "a primitive");
        b.mesh = field<int32_t>(p, "mesh", "a primitive");
        b.primitive = field<int32_t>(p, "primitive", "a primitive");
        b.vertices = field<uint64_t>(p, "vertices", "a primitive");
        b.indices = field<uint64_t>(p, "indices", "a primitive");
        b.hash = field<uint32_t>(p, "hash", "a primitive");
        f.primitives.push_back(b);
    }
    return f;
}

const char* const kBakeAgain = "; bake the sweep again from the file as it is now";

// Names the first thing the file no longer has as the sweep was bound to it: a primitive
// first, which says the most.
void check_bound(const Scene& scene, const Fingerprint& bound) {
    const Fingerprint now = fingerprint_of(scene);
    const size_t n = std::min(now.primitives.size(), bound.primitives.size());
    for (size_t i = 0; i < n; ++i) {
        const BoundPrimitive &a = now.primitives[i], &b = bound.primitives[i];
        if (a == b) continue;
        const std::string here = "mesh " + std::to_string(a.mesh) + " ('" +
                                 scene.meshes[size_t(a.mesh)].name + "') primitive " +
                                 std::to_string(a.primitive) + " on node " + std::to_string(a.node);
        if (a.node != b.node || a.mesh != b.mesh || a.primitive != b.primitive)
            throw ReadError("draws " + here + " where " + kWhat + " was bound to mesh " +
                            std::to_string(b.mesh) + " primitive " + std::to_string(b.primitive) +
                            " on node " + std::to_string(b.node) + kBakeAgain);
        if (a.vertices != b.vertices || a.indices != b.indices)
            throw ReadError(here + " has " + std::to_string(a.vertices) + " vertices and " +
                            std::to_string(a.indices) + " triangle indices where " + kWhat +
                            " was bound to " + std::to_string(b.vertices) + " and " +
                            std::to_string(b.indices) + kBakeAgain);
        throw ReadError(here + " has other positions or triangles than " + kWhat +
                        " was bound to (rewritten or reordered since)" + kBakeAgain);
    }
    if (now.primitives.size() != bound.primitives.size())
        throw ReadError("draws " + std::to_string(now.primitives.size()) +
                        " mesh primitives where " + kWhat + " was bound to " +
                        std::to_string(bound.primitives.size()) + kBakeAgain);
    if (now.nodes.size() != bound.nodes.size())
        throw ReadError("has " + std::to_string(now.nodes.size()) + " nodes where " + kWhat +
                        " was bound to " + std::to_string(bound.nodes.size()) + kBakeAgain);
    if (now.nodes != bound.nodes)
        throw ReadError("has its " + std::to_string(now.nodes.size()) +
                        " nodes in another order than " + kWhat + " was bound to" + kBakeAgain);
}

Span<const uint8_t> payload_of(const tinygltf::Model& model, const nlohmann::json& ext) {
    const size_t index = field<size_t>(ext, "bufferView");
    if (index >= model.bufferViews.size())
        throw ReadError(kWhat + " names a buffer view that does not exist");
    const tinygltf::BufferView& view = model.bufferViews[index];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
        throw ReadError(kWhat + "'s buffer view is in a buffer that does not exist");
    const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
        throw ReadError(kWhat + "'s buffer view runs past the end of its buffer");
    return {data.data() + view.byteOffset, view.byteLength};
}

}  // namespace

bool add_sweep_extension(const std::vector<uint8_t>& glb, const std::string& name,
                         const SweepAsset& asset, std::vector<uint8_t>* out, std::string* error) {
    if (!is_glb(glb)) {
        *error = name + ": is not a .glb file, whose binary chunk would carry the sweep.";
        return false;
    }
    Scene scene;
    if (!load_from_memory(glb, name, "", &scene, error)) return false;
    const Fingerprint bound = fingerprint_of(scene);
    const Fingerprint baked = fingerprint_of(asset.scene);
    if (bound.nodes != baked.nodes || !(bound.primitives == baked.primitives)) {
        *error = name +
                 ": is not the file the sweep was baked from (its nodes or vertex data "
                 "differ).";
        return false;
    }
    try {
        write_extension(glb, asset, bound, out);
        return true;
    } catch (const std::exception& e) {  // WriteError, or nlohmann's on text tinygltf took
        *error = name + ": " + e.what() + ".";
        return false;
    }
}

bool read_sweep_extension(const std::vector<uint8_t>& bytes, const tinygltf::Model& model,
                          const std::string& name, SweepAsset* asset, bool* found,
                          std::string* error) {
    *found = model.extensions.count(kSweepExtension) > 0;
    if (!*found) return true;
    try {
        const std::string_view text = json_text(bytes);
        const nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end());
        const nlohmann::json& ext = doc.at("extensions").at(kSweepExtension);
        if (!ext.is_object()) throw ReadError(kWhat + " is not an object");
        const int version = field<int>(ext, "version");
        if (version != kSweepExtensionVersion)
            throw ReadError(kWhat + " is version " + std::to_string(version) +
                            ", which this sweepskin does not read (it reads version " +
                            std::to_string(kSweepExtensionVersion) + ")");
        check_bound(asset->scene, parse_fingerprint(ext));
        const Span<const uint8_t> payload = payload_of(model, ext);
        if (deserialize_sweep(payload, name, asset, error)) return true;
        // "NAME: its ... payload has a corrupt LIMB section (CRC mismatch)."
        error->insert(name.size() + 2, std::string("its ") + kSweepExtension + " payload ");
        return false;
    } catch (const ReadError& e) {
        *error = name + ": " + e.what() + ".";
        return false;
    } catch (const nlohmann::json::exception&) {
        *error = name + ": " + kWhat + " cannot be read from its JSON.";
        return false;
    }
}

}  // namespace sweepskin::gltf
