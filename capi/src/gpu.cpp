// The GPU deformer (gpu::ComputeDeformer) in the caller's GL 4.3 context. Built without the GPU
// backend (SWEEPSKIN_BUILD_GPU off), every call but the desc's init is UNSUPPORTED.
#include <string>

#include "handles.h"
#if SWEEPSKIN_C_GPU
#include "sweepskin/gpu/deformer.h"
#endif

using namespace sweepskin;
using namespace sweepskin::c;

void sweepskin_gpu_desc_init(sweepskin_gpu_desc* desc) {
    if (desc) *desc = {sizeof(sweepskin_gpu_desc), 0};
}

#if SWEEPSKIN_C_GPU

struct sweepskin_gpu_deformer {
    uint32_t tag = kGpuTag;
    const sweepskin_asset* asset = nullptr;
    gpu::ComputeDeformer deformer;
};

sweepskin_status sweepskin_gpu_deformer_create(const sweepskin_asset* asset,
                                               const sweepskin_gpu_desc* desc,
                                               sweepskin_gpu_deformer** out) {
    return guarded([&] {
        if (!live(asset, kAssetTag, "asset")) return SWEEPSKIN_INVALID_HANDLE;
        sweepskin_gpu_desc d;
        sweepskin_gpu_desc_init(&d);
        if (!out || (desc && !read_struct(desc, &d)))
            return fail(
                SWEEPSKIN_INVALID_ARGUMENT,
                "sweepskin_gpu_deformer_create: null out, or the desc's struct_size unset.");
        sweepskin_gpu_deformer* gpu = create_block<sweepskin_gpu_deformer>();
        if (!gpu) return SWEEPSKIN_OUT_OF_MEMORY;
        gpu->asset = asset;
        gpu::DeformerOptions options;
        options.tangents = d.tangents != 0;
        std::string error;
        bool made = false;
        try {
            made = asset->rig ? gpu::ComputeDeformer::create(asset->asset, *asset->rig,
                                                             &gpu->deformer, &error, options)
                              : gpu::ComputeDeformer::create(asset->asset.scene, &gpu->deformer,
                                                             &error, options);
        } catch (...) {
            destroy_block(gpu);
            throw;
        }
        if (!made) {
            destroy_block(gpu);
            return fail(SWEEPSKIN_GPU_ERROR, "%s: %s", asset->asset.scene.source.c_str(),
                        error.c_str());
        }
        *out = gpu;
        return SWEEPSKIN_OK;
    });
}

sweepskin_status sweepskin_gpu_deformer_destroy(sweepskin_gpu_deformer* gpu) {
    if (!gpu) return SWEEPSKIN_OK;
    if (!live(gpu, kGpuTag, "GPU deformer")) return SWEEPSKIN_INVALID_HANDLE;
    destroy_block(gpu);
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_gpu_deformer_bind_output(sweepskin_gpu_deformer* gpu, uint32_t buffer,
                                                    size_t offset, size_t stride) {
    return guarded([&] {
        if (!live(gpu, kGpuTag, "GPU deformer")) return SWEEPSKIN_INVALID_HANDLE;
        std::string error;
        if (!gpu->deformer.bind_output(buffer, offset, stride, &error))
            return fail(SWEEPSKIN_INVALID_ARGUMENT, "%s: %s",
                        gpu->asset->asset.scene.source.c_str(), error.c_str());
        return SWEEPSKIN_OK;
    });
}

sweepskin_status sweepskin_gpu_deformer_output(const sweepskin_gpu_deformer* gpu, uint32_t* buffer,
                                               size_t* stride) {
    if (!live(gpu, kGpuTag, "GPU deformer")) return SWEEPSKIN_INVALID_HANDLE;
    if (!buffer || !stride)
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "sweepskin_gpu_deformer_output: null outputs.");
    *buffer = gpu->deformer.output_buffer();
    *stride = gpu->deformer.output_stride();
    return SWEEPSKIN_OK;
}

sweepskin_status sweepskin_gpu_deformer_update(sweepskin_gpu_deformer* gpu,
                                               const sweepskin_instance* instance,
                                               const sweepskin_scratch* scratch) {
    if (!live(gpu, kGpuTag, "GPU deformer") || !live(instance, kInstanceTag, "instance"))
        return SWEEPSKIN_INVALID_HANDLE;
    const char* source = gpu->asset->asset.scene.source.c_str();
    if (instance->asset != gpu->asset)
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "%s: the instance is of another asset.", source);
    if (const sweepskin_status s = check_update(*instance, scratch)) return s;
    const SweepState* frame =
        instance->character.deformer == Deformer::sweep ? scratch->frame.get() : nullptr;
    if (!gpu->deformer.update(instance->character, frame))
        return fail(SWEEPSKIN_INVALID_ARGUMENT, "%s: the GPU deformer cannot draw this instance.",
                    source);
    return SWEEPSKIN_OK;
}

#else

namespace {
sweepskin_status no_gpu() {
    return fail(SWEEPSKIN_UNSUPPORTED, "sweepskin: this build has no GPU backend.");
}
}  // namespace

sweepskin_status sweepskin_gpu_deformer_create(const sweepskin_asset*, const sweepskin_gpu_desc*,
                                               sweepskin_gpu_deformer**) {
    return no_gpu();
}
sweepskin_status sweepskin_gpu_deformer_destroy(sweepskin_gpu_deformer* gpu) {
    return gpu ? no_gpu() : SWEEPSKIN_OK;
}
sweepskin_status sweepskin_gpu_deformer_bind_output(sweepskin_gpu_deformer*, uint32_t, size_t,
                                                    size_t) {
    return no_gpu();
}
sweepskin_status sweepskin_gpu_deformer_output(const sweepskin_gpu_deformer*, uint32_t*, size_t*) {
    return no_gpu();
}
sweepskin_status sweepskin_gpu_deformer_update(sweepskin_gpu_deformer*, const sweepskin_instance*,
                                               const sweepskin_scratch*) {
    return no_gpu();
}

#endif
