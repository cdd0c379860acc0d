// Instances (a character of an asset), their pose and shape, the per-thread scratch, and the
// deform into the caller's buffer.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "handles.h"
#include "sweepskin/transform.h"

namespace sweepskin::c {
namespace {

constexpr size_t kLayoutStart = (sizeof(sweepskin_instance) + alignof(OutputPrimitive) - 1) /
                                alignof(OutputPrimitive) * alignof(OutputPrimitive);

size_t instance_bytes(const sweepskin_asset& asset) {
    return kLayoutStart + asset.primitive_count * sizeof(OutputPrimitive);
}

const char* source(const sweepskin_instance& instance) {
    return instance.asset->asset.scene.source.c_str();
}

bool aligned(size_t offset) {
    return offset == SWEEPSKIN_NO_ATTRIBUTE || offset % alignof(float) == 0;
}

sweepskin_status check_format(const sweepskin_vertex_format& f) {
    if (f.stride == 0 || !aligned(f.stride) || f.position == SWEEPSKIN_NO_ATTRIBUTE ||
        !aligned(f.position) || !aligned(f.normal) || !aligned(f.tangent))
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "sweepskin: a vertex format needs a position, and its stride and offsets in "
                    "multiples of 4 bytes.");
    if (f.tangent != SWEEPSKIN_NO_ATTRIBUTE && f.normal == SWEEPSKIN_NO_ATTRIBUTE)
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "sweepskin: a vertex format with tangents needs normals.");
    return SWEEPSKIN_OK;
}

// The format for every primitive of the instance's asset, in its layout table.
void write_layout(sweepskin_instance& instance, const sweepskin_vertex_format& f) {
    const std::vector<OutputPrimitive> layout =
        interleaved_layout(instance.asset->asset.scene, f.stride, f.position, f.normal, f.tangent);
    std::copy(layout.begin(), layout.end(), instance.layout);
}

sweepskin_status to_deformer(const sweepskin_asset& asset, sweepskin_deformer in, Deformer* out) {
    switch (in) {
        case SWEEPSKIN_DEFORMER_LBS:
            *out = Deformer::lbs;
            return SWEEPSKIN_OK;
        case SWEEPSKIN_DEFORMER_DQS:
            *out = Deformer::dqs;
            return SWEEPSKIN_OK;
        case SWEEPSKIN_DEFORMER_SWEEP:
            if (!asset.rig)
                return fail(SWEEPSKIN_UNSUPPORTED,
                            "%s: has no baked sweep, so it is drawn by skinning only.",
                            asset.asset.scene.source.c_str());
            *out = Deformer::sweep;
            return SWEEPSKIN_OK;
    }
    return fail(SWEEPSKIN_INVALID_ARGUMENT, "sweepskin: %d is no sweepskin_deformer.", int(in));
}

// Whether `scratch` is what the instance's deformer reads (the sweep; skinning reads none):
// of its asset, and when deforming, holding the instance's last update.
sweepskin_status check_scratch(const sweepskin_instance& instance, const sweepskin_scratch* scratch,
                               bool updating) {
    if (instance.character.deformer != Deformer::sweep) return SWEEPSKIN_OK;
    if (!live(scratch, kScratchTag, "scratch")) return SWEEPSKIN_INVALID_HANDLE;
    if (scratch->asset != instance.asset)
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "%s: the scratch was made for another asset.",
                    source(instance));
    if (!updating && scratch->posed != &instance)
        return fail(SWEEPSKIN_WRONG_STATE,
                    "%s: the scratch holds no update of this instance (deform with the scratch "
                    "that its last update wrote).",
                    source(instance));
    return SWEEPSKIN_OK;
}

void destroy(sweepskin_instance* instance) {
    const bool own = !instance->in_place;
    instance->tag = 0;
    instance->~sweepskin_instance();
    if (own) release(instance);
}

// An instance in `memory` (null: from the allocator), `desc` checked first.
sweepskin_status create(const sweepskin_asset* asset, const sweepskin_instance_desc* desc,
                        void* memory, sweepskin_instance** out) {
    sweepskin_instance_desc d;
    sweepskin_instance_desc_init(&d);
    if (!asset->rig) d.deformer = SWEEPSKIN_DEFORMER_LBS;
    if (desc && !read_struct(desc, &d))
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "sweepskin: the instance desc's struct_size is unset.");
    Deformer deformer = Deformer::lbs;
    if (const sweepskin_status s = to_deformer(*asset, d.deformer, &deformer)) return s;
    if (const sweepskin_status s = check_format(d.format)) return s;
    const bool in_place = memory != nullptr;
    if (!in_place && !(memory = allocate(instance_bytes(*asset)))) return SWEEPSKIN_OUT_OF_MEMORY;
    struct Undo {  // on any failure below
        sweepskin_instance* instance;
        ~Undo() {
            if (instance) destroy(instance);
        }
    } undo{new (memory) sweepskin_instance()};
    sweepskin_instance& instance = *undo.instance;
    instance.in_place = in_place;
    instance.asset = asset;
    instance.layout =
        new (static_cast<char*>(memory) + kLayoutStart) OutputPrimitive[asset->primitive_count];
    std::string error;
    if (!make_character(asset->asset, asset->rig, deformer, &instance.character, &error))
        return fail(SWEEPSKIN_UNSUPPORTED, "%s", error.c_str());
    write_layout(instance, d.format);
    *out = &instance;
    undo.instance = nullptr;
    return SWEEPSKIN_OK;
}

bool in_range(float value, float low, float high) {
    return std::isfinite(value) && value >= low && value <= high;
}

}  // namespace

sweepskin_status check_update(const sweepskin_instance& instance,
                              const sweepskin_scratch* scratch) {
    if (!instance.updated)
        return fail(SWEEPSKIN_WRONG_STATE,
                    "%s: deforming needs an update after the instance was made or its deformer "
                    "changed.",
                    source(instance));
    return check_scratch(instance, scratch, false);
}

}  // namespace sweepskin::c

using namespace sweepskin;
using namespace sweepskin::c;

void sweepskin_vertex_format_init(sweepskin_vertex_format* format) {
    if (format) *format = {sizeof(sweepskin_vertex_format), 24, 0, 12, SWEEPSKIN_NO_ATTRIBUTE};
}

void sweepskin_instance_desc_init(sweepskin_instance_desc* desc) {
    if (!desc) return;
    desc->struct_size = sizeof(sweepskin_instance_desc);
    desc->deformer = SWEEPSKIN_DEFORMER_SWEEP;
    sweepskin_vertex_format_init(&desc->format);
}

void sweepskin_limb_controls_init(sweepskin_limb_controls* controls) {
    if (controls) *controls = {sizeof(sweepskin_limb_controls), 1.0f, 1.0f, 1.0f, 0.0f};
}

sweepskin_status sweepskin_instance_size(const sweepskin_asset* asset, size_t* bytes,
                                         size_t* cpp_bytes) {
    if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
    if (!bytes) return fail(SWEEPSKIN_INVALID_ARGUMENT, "sweepskin_instance_size: null bytes.");
    *bytes = instance_bytes(*asset);
    if (cpp_bytes) *cpp_bytes = asset->instance_cpp_bytes;
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_create(const sweepskin_asset* asset,
                                           const sweepskin_instance_desc* desc,
                                           sweepskin_instance** out) {
    return guarded([&] {
        if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
        if (!out) return fail(SWEEPSKIN_INVALID_ARGUMENT, "sweepskin_instance_create: null out.");
        return create(asset, desc, nullptr, out);
    });
}

sweepskin_status sweepskin_instance_create_in_place(const sweepskin_asset* asset,
                                                    const sweepskin_instance_desc* desc,
                                                    void* memory, size_t size,
                                                    sweepskin_instance** out) {
    return guarded([&] {
        if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
        if (!out || !memory || reinterpret_cast<uintptr_t>(memory) % kAlignment != 0 ||
            size < instance_bytes(*asset))
            return fail(SWEEPSKIN_INVALID_ARGUMENT,
                        "sweepskin_instance_create_in_place: needs %zu bytes aligned to %zu (given "
                        "%zu at %p) and an out pointer.",
                        instance_bytes(*asset), kAlignment, size, memory);
        return create(asset, desc, memory, out);
    });
}

sweepskin_status sweepskin_instance_destroy(sweepskin_instance* instance) {
    if (!instance) return SWEEPSKIN_OK;
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    destroy(instance);
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_set_deformer(sweepskin_instance* instance,
                                                 sweepskin_deformer deformer) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    Deformer d = Deformer::lbs;
    if (const sweepskin_status s = to_deformer(*instance->asset, deformer, &d)) return s;
    set_deformer(instance->character, d);
    instance->updated = false;
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_set_vertex_format(sweepskin_instance* instance,
                                                      const sweepskin_vertex_format* format) {
    return guarded([&] {
        if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
        sweepskin_vertex_format f;
        sweepskin_vertex_format_init(&f);
        if (!format || !read_struct(format, &f))
            return fail(SWEEPSKIN_INVALID_ARGUMENT,
                        "sweepskin_instance_set_vertex_format: null format or struct_size unset.");
        if (const sweepskin_status s = check_format(f)) return s;
        write_layout(*instance, f);
        return SWEEPSKIN_OK;
    });
}

sweepskin_status sweepskin_instance_pose_clip(sweepskin_instance* instance, uint32_t clip,
                                              float time) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    const size_t clips = instance->asset->asset.scene.clips.size();
    if (clip >= clips || !std::isfinite(time))
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "%s: clip %u at %g s is no pose (%zu clips; times must be finite).",
                    source(*instance), clip, double(time), clips);
    pose_clip(instance->character, int32_t(clip), time);
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_pose_rest(sweepskin_instance* instance) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    pose_clip(instance->character, -1, 0.0f);
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_set_locals(sweepskin_instance* instance, const float* matrices,
                                               size_t count, size_t stride) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    std::vector<Transform>& locals = instance->character.pose.locals;
    if (!matrices || reinterpret_cast<uintptr_t>(matrices) % alignof(float) != 0 ||
        count != locals.size() || stride < sizeof(glm::mat4) || !aligned(stride))
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "%s: needs %zu aligned joint matrices at least 64 bytes apart (given %zu, "
                    "%zu bytes apart).",
                    source(*instance), locals.size(), count, stride);
    const auto matrix = [&](size_t i) {
        glm::mat4 m;
        std::memcpy(&m, reinterpret_cast<const char*>(matrices) + i * stride, sizeof m);
        return m;
    };
    for (size_t i = 0; i < count; ++i) {  // all checked before any is written
        const glm::mat4 m = matrix(i);
        Transform t;
        bool finite = true;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) finite = finite && std::isfinite(m[c][r]);
        if (!finite || !decompose(m, &t))
            return fail(SWEEPSKIN_INVALID_ARGUMENT,
                        "%s: joint %zu's matrix is not a finite affine transform.",
                        source(*instance), i);
    }
    for (size_t i = 0; i < count; ++i) decompose(matrix(i), &locals[i]);
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_set_limb_controls(sweepskin_instance* instance, uint32_t limb,
                                                      const sweepskin_limb_controls* controls) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    std::vector<LimbControls>& all = instance->character.shape.controls;
    sweepskin_limb_controls c;
    sweepskin_limb_controls_init(&c);
    if (limb >= all.size() || !controls || !read_struct(controls, &c))
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "%s: has no limb %u (%zu limbs), or no controls.",
                    source(*instance), limb, all.size());
    if (!in_range(c.scale, 0.01f, 10.0f) || !in_range(c.scale_x, 0.01f, 10.0f) ||
        !in_range(c.scale_y, 0.01f, 10.0f) || !in_range(c.muscle, -0.99f, 10.0f))
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "%s: limb %u's scales must lie in 0.01 to 10 and its muscle in -0.99 to 10.",
                    source(*instance), limb);
    all[limb] = {c.scale, c.scale_x, c.scale_y, c.muscle};
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_set_keep_volume(sweepskin_instance* instance, int32_t keep) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    instance->character.shape.keep_volume = keep != 0;
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_scratch_create(const sweepskin_asset* asset, sweepskin_scratch** out) {
    return guarded([&] {
        if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
        if (!out) return fail(SWEEPSKIN_INVALID_ARGUMENT, "sweepskin_scratch_create: null out.");
        sweepskin_scratch* scratch = create_block<sweepskin_scratch>();
        if (!scratch) return SWEEPSKIN_OUT_OF_MEMORY;
        scratch->asset = asset;
        try {
            scratch->frame = make_sweep_state(asset->asset);
        } catch (...) {
            destroy_block(scratch);
            throw;
        }
        *out = scratch;
        return SWEEPSKIN_OK;
    });
}

sweepskin_status sweepskin_scratch_destroy(sweepskin_scratch* scratch) {
    if (!scratch) return SWEEPSKIN_OK;
    if (!live(scratch, kScratchTag, "scratch")) return SWEEPSKIN_INVALID_HANDLE;
    destroy_block(scratch);
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_update(sweepskin_instance* instance,
                                           sweepskin_scratch* scratch) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    if (const sweepskin_status s = check_scratch(*instance, scratch, true)) return s;
    SweepState* frame =
        instance->character.deformer == Deformer::sweep ? scratch->frame.get() : nullptr;
    if (!update_character(instance->character, frame))
        return fail(SWEEPSKIN_INTERNAL_ERROR, "%s: the character could not be updated.",
                    source(*instance));
    if (frame) scratch->posed = instance;
    instance->updated = true;
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_instance_deform(const sweepskin_instance* instance,
                                           const sweepskin_scratch* scratch, void* buffer,
                                           size_t size, size_t first, size_t count) {
    if (!live(instance, kInstanceTag, "instance")) return SWEEPSKIN_INVALID_HANDLE;
    if (const sweepskin_status s = check_update(*instance, scratch)) return s;
    const SweepState* frame =
        instance->character.deformer == Deformer::sweep ? scratch->frame.get() : nullptr;
    const CharacterJob job{&instance->character,
                           frame,
                           first,
                           count,
                           {instance->layout, instance->asset->primitive_count},
                           buffer,
                           size};
    if (!job.run())
        return fail(
            SWEEPSKIN_INVALID_ARGUMENT,
            "%s: vertices [%zu, %zu + %zu) of %zu do not fit a buffer of %zu bytes at %p in "
            "the instance's vertex format (too small, null or misaligned).",
            source(*instance), first, first, count, vertex_count(instance->asset->asset.scene),
            size, buffer);
    return SWEEPSKIN_OK;
}
