// Assets: a .sweep, .glb or .gltf from a file or memory, and what callers look up in one.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "handles.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::c {
namespace {

// The bytes a character's pose and shape arrays take (what make_character allocates and keeps).
template <typename T>
size_t bytes_of(const std::vector<T>& v) {
    return v.capacity() * sizeof(T);
}
size_t character_bytes(const Character& c) {
    const ScenePose& p = c.pose;
    const SweepShape& s = c.shape;
    return bytes_of(p.locals) + bytes_of(p.weights) + bytes_of(p.models) +
           bytes_of(p.skin_matrices) + bytes_of(p.skin_offsets) +
           bytes_of(p.skin_dual_quaternions) + bytes_of(p.skin_bind_corrections) +
           bytes_of(p.skin_models) + bytes_of(s.controls) + bytes_of(s.target_volume) +
           bytes_of(s.target_controls) + bytes_of(s.target_edits);
}

sweepskin_status load(Span<const uint8_t> bytes, const std::string& name, sweepskin_asset** out) {
    sweepskin_asset* handle = create_block<sweepskin_asset>();
    if (!handle) return SWEEPSKIN_OUT_OF_MEMORY;
    std::string error;
    bool baked = false;
    std::shared_ptr<SweepRig> rig;
    if (!gltf::load_character_from_memory(bytes, name, &handle->asset, &baked, &error) ||
        (baked && !(rig = make_sweep_rig(handle->asset, &error)))) {
        destroy_block(handle);
        return fail(SWEEPSKIN_FORMAT_ERROR, "%s", error.c_str());
    }
    handle->rig = std::move(rig);
    for (const MeshInstance& inst : handle->asset.scene.instances)
        handle->primitive_count += handle->asset.scene.meshes[inst.mesh].primitives.size();
    Character probe;
    make_character(handle->asset, handle->rig, Deformer::lbs, &probe, &error);
    handle->instance_cpp_bytes = character_bytes(probe);
    *out = handle;
    return SWEEPSKIN_OK;
}

// Index of the first of `count` entries whose name(i) is `name`.
template <typename Name>
sweepskin_status find(const char* name, size_t count, Name&& name_of, const char* what,
                      const sweepskin_asset* asset, uint32_t* index) {
    if (!name || !index)
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "sweepskin: a null name or index.");
    for (size_t i = 0; i < count; ++i)
        if (name_of(i) == name) {
            *index = uint32_t(i);
            return SWEEPSKIN_OK;
        }
    return fail(SWEEPSKIN_NOT_FOUND, "%s: has no %s named '%s'.", asset->asset.scene.source.c_str(),
                what, name);
}

}  // namespace
}  // namespace sweepskin::c

using namespace sweepskin;
using namespace sweepskin::c;

sweepskin_status sweepskin_asset_load_memory(const void* bytes, size_t size, const char* name,
                                             sweepskin_asset** out) {
    return guarded([&] {
        if (!out || (!bytes && size > 0))
            return fail(SWEEPSKIN_INVALID_ARGUMENT,
                        "sweepskin_asset_load_memory: null bytes or output.");
        return load({static_cast<const uint8_t*>(bytes), size}, name ? name : "<memory>", out);
    });
}

sweepskin_status sweepskin_asset_load_file(const char* path, sweepskin_asset** out) {
    return guarded([&] {
        if (!path || !out)
            return fail(SWEEPSKIN_INVALID_ARGUMENT,
                        "sweepskin_asset_load_file: null path or output.");
        std::error_code ec;
        std::FILE* file =
            std::filesystem::is_directory(path, ec) ? nullptr : std::fopen(path, "rb");
        long size = -1;
        if (file && std::fseek(file, 0, SEEK_END) == 0) size = std::ftell(file);
        if (size < 0 || std::fseek(file, 0, SEEK_SET) != 0) {
            if (file) std::fclose(file);
            return fail(SWEEPSKIN_FILE_ERROR, "%s: cannot read the file.", path);
        }
        void* bytes = allocate(size_t(size));
        const bool read = bytes && std::fread(bytes, 1, size_t(size), file) == size_t(size);
        std::fclose(file);
        if (!read) {
            if (!bytes) return SWEEPSKIN_OUT_OF_MEMORY;
            release(bytes);
            return fail(SWEEPSKIN_FILE_ERROR, "%s: cannot read the file.", path);
        }
        struct Release {
            void* bytes;
            ~Release() { release(bytes); }
        } release_bytes{bytes};
        return load({static_cast<const uint8_t*>(bytes), size_t(size)}, path, out);
    });
}

sweepskin_status sweepskin_asset_destroy(sweepskin_asset* asset) {
    if (!asset) return SWEEPSKIN_OK;
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    destroy_block(asset);
    return SWEEPSKIN_OK;
}

void sweepskin_asset_info_init(sweepskin_asset_info* info) {
    if (info) *info = {sizeof(sweepskin_asset_info), 0, 0, 0, 0, 0, 0.0f};
}

sweepskin_status sweepskin_asset_get_info(const sweepskin_asset* asset,
                                          sweepskin_asset_info* info) {
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    if (!info || info->struct_size < sizeof(size_t))
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "sweepskin_asset_get_info: null info, or its struct_size unset.");
    const Scene& scene = asset->asset.scene;
    sweepskin_asset_info full = {sizeof(sweepskin_asset_info),
                                 vertex_count(scene),
                                 uint32_t(scene.skeleton.size()),
                                 uint32_t(scene.clips.size()),
                                 uint32_t(asset->asset.limbs.size()),
                                 0,
                                 asset->asset.height};
    for (const Mesh& mesh : scene.meshes)
        for (const Primitive& prim : mesh.primitives)
            if (!prim.tangents.empty()) full.has_tangents = 1;
    const size_t size = info->struct_size < sizeof full ? info->struct_size : sizeof full;
    std::memcpy(reinterpret_cast<char*>(info) + sizeof(size_t),
                reinterpret_cast<const char*>(&full) + sizeof(size_t), size - sizeof(size_t));
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_asset_find_clip(const sweepskin_asset* asset, const char* name,
                                           uint32_t* index) {
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    const auto& clips = asset->asset.scene.clips;
    return find(
        name, clips.size(), [&](size_t i) -> const std::string& { return clips[i].name; }, "clip",
        asset, index);
}

sweepskin_status sweepskin_asset_find_limb(const sweepskin_asset* asset, const char* name,
                                           uint32_t* index) {
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    const auto& limbs = asset->asset.limbs;
    return find(
        name, limbs.size(), [&](size_t i) -> const std::string& { return limbs[i].name; }, "limb",
        asset, index);
}

sweepskin_status sweepskin_asset_find_joint(const sweepskin_asset* asset, const char* name,
                                            uint32_t* index) {
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    const auto& names = asset->asset.scene.skeleton.names;
    return find(
        name, names.size(), [&](size_t i) -> const std::string& { return names[i]; }, "joint",
        asset, index);
}

sweepskin_status sweepskin_asset_clip(const sweepskin_asset* asset, uint32_t index,
                                      const char** name, float* start, float* duration) {
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    const auto& clips = asset->asset.scene.clips;
    if (index >= clips.size())
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "%s: has no clip %u (%zu clips).",
                    asset->asset.scene.source.c_str(), index, clips.size());
    if (name) *name = clips[index].name.c_str();
    if (start) *start = clips[index].start;
    if (duration) *duration = clips[index].duration;
    return SWEEPSKIN_OK;
}
