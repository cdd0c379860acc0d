// What the C API's sources share: the handles behind the header's opaque types (each begins with
// a tag naming its kind, cleared when it is destroyed), the allocator hook, the per-thread error
// and the boundary that turns C++ exceptions into status codes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <new>

#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/sweep_deformer.h"
#include "sweepskin/sweepskin.h"

namespace sweepskin::c {

// Tags of the live handles (four letters each); a destroyed handle's tag is 0.
enum Tag : uint32_t {
    kAssetTag = 0x53534131,     // "SSA1"
    kInstanceTag = 0x53534931,  // "SSI1"
    kScratchTag = 0x53535331,   // "SSS1"
    kGpuTag = 0x53534731,       // "SSG1"
};

// The blocks handed out are aligned to this (the allocator's promise, checked).
constexpr size_t kAlignment = 16;

// `size` bytes through the allocator (sweepskin_set_allocator), counted as live until release;
// null with the thread's error set when it has none to give.
void* allocate(size_t size);
void release(void* memory);

// Sets the calling thread's last error to printf's `format` and returns `status`. Never
// allocates: the message is cut at the buffer's end.
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
sweepskin_status
fail(sweepskin_status status, const char* format, ...);

// Runs `body` (returning a sweepskin_status); any exception it throws becomes a status.
template <typename Body>
sweepskin_status guarded(Body&& body) noexcept {
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return fail(SWEEPSKIN_OUT_OF_MEMORY, "sweepskin: out of memory.");
    } catch (const std::exception& e) {
        return fail(SWEEPSKIN_INTERNAL_ERROR, "sweepskin: unexpected error: %s.", e.what());
    } catch (...) {
        return fail(SWEEPSKIN_INTERNAL_ERROR, "sweepskin: unexpected error.");
    }
}

// `handle` when it is a live handle with `tag`, else null with the thread's error naming `what`.
template <typename Handle>
Handle* live(Handle* handle, Tag tag, const char* what) {
    if (handle && handle->tag == tag) return handle;
    fail(SWEEPSKIN_INVALID_HANDLE, "sweepskin: the %s handle is %s.", what,
         handle ? "not a live one (destroyed, or of another kind)" : "null");
    return nullptr;
}

// `in`'s fields that its struct_size covers over the defaults in `out` (a struct of an older
// caller is shorter); false when it does not even cover struct_size.
template <typename Struct>
bool read_struct(const Struct* in, Struct* out) {
    if (in->struct_size < sizeof(size_t)) return false;
    std::memcpy(out, in, in->struct_size < sizeof(Struct) ? in->struct_size : sizeof(Struct));
    out->struct_size = sizeof(Struct);
    return true;
}

// A T constructed in a block from allocate(); destroy_block undoes it.
template <typename T, typename... Args>
T* create_block(Args&&... args) {
    void* memory = allocate(sizeof(T));
    if (!memory) return nullptr;
    try {
        return new (memory) T(std::forward<Args>(args)...);
    } catch (...) {
        release(memory);
        throw;
    }
}
template <typename T>
void destroy_block(T* block) {
    block->tag = 0;
    block->~T();
    release(block);
}

// Whether `instance` can be deformed from its last update: there was one since it was made or
// its deformer changed, and for the sweep `scratch` holds it. The thread's error if not.
sweepskin_status check_update(const sweepskin_instance& instance, const sweepskin_scratch* scratch);

}  // namespace sweepskin::c

struct sweepskin_asset {
    uint32_t tag = sweepskin::c::kAssetTag;
    sweepskin::SweepAsset asset;
    std::shared_ptr<const sweepskin::SweepRig> rig;  // null: skinning only
    size_t primitive_count = 0;                      // the vertex format's table entries
    size_t instance_cpp_bytes = 0;                   // a character's pose and shape arrays
};

struct sweepskin_scratch {
    uint32_t tag = sweepskin::c::kScratchTag;
    const sweepskin_asset* asset = nullptr;
    sweepskin::SweepStatePtr frame;
    const sweepskin_instance* posed = nullptr;  // the instance whose update it holds
};

// Followed in its block by asset->primitive_count OutputPrimitives (the vertex format per
// primitive), so that deforms on many threads read one table and build none.
struct sweepskin_instance {
    uint32_t tag = sweepskin::c::kInstanceTag;
    bool in_place = false;  // in caller memory, not the allocator's
    bool updated = false;   // since the last change of deformer
    const sweepskin_asset* asset = nullptr;
    sweepskin::Character character;
    sweepskin::OutputPrimitive* layout = nullptr;
};
