/* sweepskin's C API (C99; libsweepskin_c.so, CMake target sweepskin::c): load a character, pose
 * it, deform it into the caller's vertex buffers on the CPU or in the caller's GL 4.3 context.
 * Only C types cross it, and no C++ exception, abort or exit ever does.
 *
 * Status: every call but sweepskin_version and sweepskin_last_error returns a sweepskin_status.
 * On failure sweepskin_last_error() gives one sentence saying why, kept per thread until the
 * thread's next failure (a success leaves it as it was). Null, freed and foreign handles are
 * refused with SWEEPSKIN_INVALID_HANDLE where the handle's tag shows it (a freed handle's memory
 * may have been reused, which no tag can see), sizes and strides are checked, never trusted.
 *
 * Threads: an asset is immutable once loaded and shared by any number of instances on any
 * number of threads. An instance is one character; calls on one instance are not concurrent,
 * except sweepskin_instance_deform over disjoint vertex ranges, which may run on many threads
 * at once after the instance's update. A scratch is one thread's frame memory: update writes
 * the frame there, and deform reads it, so a thread updates character after character with its
 * own scratch, and threads splitting one character read the scratch of the thread that updated
 * it. The GPU deformer's calls need its GL context current on the calling thread.
 *
 * Memory: everything this layer allocates (handles, the layout tables, a file's bytes while it
 * loads) goes through the allocator set by sweepskin_set_allocator (malloc and free by default);
 * an instance may instead live in caller memory of sweepskin_instance_size bytes. The C++ code
 * underneath uses C++'s operator new: for temporaries while a handle is made or a vertex format
 * set (a glTF file's bytes are copied for its parser), and for the arrays a handle keeps until
 * it is destroyed: the asset's meshes, clips and rig, an instance's joint pose and limb shape
 * (sweepskin_instance_size reports those bytes too), a scratch's frame, the GPU deformer's
 * tables. Per frame (pose, controls, update, deform, GPU update) nothing allocates.
 *
 * Destroying a null handle does nothing and returns SWEEPSKIN_OK, as free(NULL) does.
 *
 * Extending: structs passed in begin with struct_size = sizeof(the struct) as the caller was
 * compiled (their _init functions set it and the defaults); the library reads only the fields
 * inside it, so a newer library takes an older program's structs. */
#ifndef SWEEPSKIN_SWEEPSKIN_H
#define SWEEPSKIN_SWEEPSKIN_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#if defined(sweepskin_c_EXPORTS)
#define SWEEPSKIN_C_API __declspec(dllexport)
#else
#define SWEEPSKIN_C_API __declspec(dllimport)
#endif
#else
#define SWEEPSKIN_C_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sweepskin_status {
    SWEEPSKIN_OK = 0,
    SWEEPSKIN_INVALID_ARGUMENT =
        1,                        /* a null pointer, a size, stride, index or value out of range */
    SWEEPSKIN_INVALID_HANDLE = 2, /* null, destroyed, or a handle of another kind */
    SWEEPSKIN_FILE_ERROR = 3,     /* the file cannot be read */
    SWEEPSKIN_FORMAT_ERROR = 4,   /* the bytes are no valid .sweep, .glb or .gltf */
    SWEEPSKIN_OUT_OF_MEMORY = 5,  /* the allocator returned null, or C++'s operator new threw */
    SWEEPSKIN_NOT_FOUND = 6,      /* no clip, limb or joint of that name */
    SWEEPSKIN_UNSUPPORTED = 7,    /* e.g. the sweep for an asset without limbs, no GPU build */
    SWEEPSKIN_WRONG_STATE = 8,    /* a call out of order: deform before update, allocator in use */
    SWEEPSKIN_GPU_ERROR = 9,      /* no GL 4.3 context current, or GL failed */
    SWEEPSKIN_INTERNAL_ERROR = 10 /* a bug: an unexpected C++ exception stopped at the boundary */
} sweepskin_status;

/* "major.minor.patch" of the library, e.g. "0.1.0". */
SWEEPSKIN_C_API const char* sweepskin_version(void);
/* The calling thread's last failure, one sentence ("" before any); valid until its next one. */
SWEEPSKIN_C_API const char* sweepskin_last_error(void);
/* The enumerator's name without the prefix ("OK", "INVALID_HANDLE", ...); "?" for others. */
SWEEPSKIN_C_API const char* sweepskin_status_name(sweepskin_status status);

/* ---- memory ---- */

/* allocate returns `size` bytes aligned to 16 (null when out of memory); release frees what it
 * returned. Both may be called from any thread. */
typedef struct sweepskin_allocator {
    size_t struct_size;
    void* (*allocate)(void* user, size_t size);
    void (*release)(void* user, void* memory);
    void* user;
} sweepskin_allocator;

/* Sets the allocator of every later allocation; null restores malloc and free. Only while no
 * handle exists (at start-up, typically): SWEEPSKIN_WRONG_STATE otherwise. */
SWEEPSKIN_C_API sweepskin_status sweepskin_set_allocator(const sweepskin_allocator* allocator);

/* ---- assets ---- */

typedef struct sweepskin_asset sweepskin_asset;

/* A baked .sweep asset (the sweep of its limbs), or a .glb/.gltf character (skinning only, or
 * the sweep where the .glb carries a baked one), told apart by its first bytes. */
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_load_file(const char* path, sweepskin_asset** out);
/* The same from `size` bytes at `bytes`, read during the call only (nothing refers to them
 * afterwards; a .sweep is parsed in place, without a copy). `name` (may be null) names the
 * input in messages, and its folder resolves a .gltf's external buffers. */
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_load_memory(const void* bytes, size_t size,
                                                             const char* name,
                                                             sweepskin_asset** out);
/* Frees the asset: no instance, scratch or GPU deformer of it may be used afterwards. */
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_destroy(sweepskin_asset* asset);

typedef struct sweepskin_asset_info {
    size_t struct_size;
    size_t vertex_count;  /* vertices in the asset's order: instance by instance, primitive by
                             primitive; the range of sweepskin_instance_deform */
    uint32_t joint_count; /* nodes of the skeleton, the entries of sweepskin_instance_set_locals */
    uint32_t clip_count;
    uint32_t limb_count;  /* sweep limbs; 0 for a character without a baked sweep */
    int32_t has_tangents; /* some primitive has glTF TANGENTs */
    float height;         /* the character's size: largest bounding-box extent at bind */
} sweepskin_asset_info;
SWEEPSKIN_C_API void sweepskin_asset_info_init(sweepskin_asset_info* info);
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_get_info(const sweepskin_asset* asset,
                                                          sweepskin_asset_info* info);

/* Index of the clip, limb ("arm_left", ...) or joint (skeleton node) of this name. */
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_find_clip(const sweepskin_asset* asset,
                                                           const char* name, uint32_t* index);
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_find_limb(const sweepskin_asset* asset,
                                                           const char* name, uint32_t* index);
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_find_joint(const sweepskin_asset* asset,
                                                            const char* name, uint32_t* index);
/* Clip `index`'s name (valid while the asset lives) and its keys' time range in seconds. */
SWEEPSKIN_C_API sweepskin_status sweepskin_asset_clip(const sweepskin_asset* asset, uint32_t index,
                                                      const char** name, float* start,
                                                      float* duration);

/* ---- instances ---- */

typedef struct sweepskin_instance sweepskin_instance;

typedef enum sweepskin_deformer {
    SWEEPSKIN_DEFORMER_LBS = 0,  /* linear blend skinning, glTF 2.0's */
    SWEEPSKIN_DEFORMER_DQS = 1,  /* dual quaternion skinning */
    SWEEPSKIN_DEFORMER_SWEEP = 2 /* the ellipsoidal sweep of the limbs, LBS elsewhere */
} sweepskin_deformer;

/* Where sweepskin_instance_deform writes vertex v (in the asset's order) in the caller's
 * buffer: its position (3 floats) at byte v * stride + position, its normal (3 floats, unit) at
 * v * stride + normal, its tangent (4 floats, glTF's TANGENT) at v * stride + tangent.
 * SWEEPSKIN_NO_ATTRIBUTE leaves the normal or tangent out; tangents need normals, and are
 * written for primitives that have them only (the others' bytes are left as they are). Floats
 * 4-byte aligned; separate streams are offsets into one buffer (positions then normals: stride
 * 12, position 0, normal 12 * vertex_count). */
#define SWEEPSKIN_NO_ATTRIBUTE ((size_t)-1)
typedef struct sweepskin_vertex_format {
    size_t struct_size;
    size_t stride;   /* default 24 */
    size_t position; /* default 0 */
    size_t normal;   /* default 12 */
    size_t tangent;  /* default SWEEPSKIN_NO_ATTRIBUTE */
} sweepskin_vertex_format;
SWEEPSKIN_C_API void sweepskin_vertex_format_init(sweepskin_vertex_format* format);

typedef struct sweepskin_instance_desc {
    size_t struct_size;
    sweepskin_deformer deformer;    /* default: the sweep for an asset with limbs, else LBS */
    sweepskin_vertex_format format; /* default: sweepskin_vertex_format_init's */
} sweepskin_instance_desc;
SWEEPSKIN_C_API void sweepskin_instance_desc_init(sweepskin_instance_desc* desc);

/* Bytes an instance of `asset` needs in caller memory (`bytes`, for
 * sweepskin_instance_create_in_place; sweepskin_instance_create allocates as many through the
 * allocator), and the bytes its C++ pose and shape take from operator new (`cpp_bytes`, may be
 * null). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_size(const sweepskin_asset* asset,
                                                         size_t* bytes, size_t* cpp_bytes);
/* A character of `asset` at its stored pose; `desc` may be null for the defaults. The asset
 * must outlive it. */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_create(const sweepskin_asset* asset,
                                                           const sweepskin_instance_desc* desc,
                                                           sweepskin_instance** out);
/* The same in `size` bytes of caller memory at `memory` (16-byte aligned, at least
 * sweepskin_instance_size), which must stay until sweepskin_instance_destroy. */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_create_in_place(
    const sweepskin_asset* asset, const sweepskin_instance_desc* desc, void* memory, size_t size,
    sweepskin_instance** out);
/* Frees the instance (the caller's memory of an in-place one is the caller's again). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_destroy(sweepskin_instance* instance);

/* Changes the deformer or the vertex format from the next update (not during deforms). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_set_deformer(sweepskin_instance* instance,
                                                                 sweepskin_deformer deformer);
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_set_vertex_format(
    sweepskin_instance* instance, const sweepskin_vertex_format* format);

/* The stored pose with clip `clip` sampled at `time` seconds (clamped to the clip's keys). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_pose_clip(sweepskin_instance* instance,
                                                              uint32_t clip, float time);
/* The stored pose (no clip). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_pose_rest(sweepskin_instance* instance);
/* Every joint's local matrix relative to its parent (the skeleton's nodes in order,
 * joint_count column-major 4x4 float matrices, `stride` bytes apart, at least 64), affine with
 * no shear. A matrix that is not finite or affine is refused, the pose unchanged. */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_set_locals(sweepskin_instance* instance,
                                                               const float* matrices, size_t count,
                                                               size_t stride);

/* The sweep's shape controls of one limb (the paper's Figure 7): the moving ellipse scaled
 * (uniformly, then per axis of its plane frame; 0.01 to 10) with its surface detail kept, and
 * bulged by `muscle` mid-bone (-0.99 to 10). */
typedef struct sweepskin_limb_controls {
    size_t struct_size;
    float scale, scale_x, scale_y; /* default 1 */
    float muscle;                  /* default 0 */
} sweepskin_limb_controls;
SWEEPSKIN_C_API void sweepskin_limb_controls_init(sweepskin_limb_controls* controls);
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_set_limb_controls(
    sweepskin_instance* instance, uint32_t limb, const sweepskin_limb_controls* controls);
/* The sweep keeps each limb's bind-pose volume (non-zero, the default) or draws the plain
 * sweep (0). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_set_keep_volume(sweepskin_instance* instance,
                                                                    int32_t keep);

typedef struct sweepskin_scratch sweepskin_scratch;
/* One thread's frame memory for `asset`'s instances (the sweep's posed limbs). */
SWEEPSKIN_C_API sweepskin_status sweepskin_scratch_create(const sweepskin_asset* asset,
                                                          sweepskin_scratch** out);
SWEEPSKIN_C_API sweepskin_status sweepskin_scratch_destroy(sweepskin_scratch* scratch);

/* The joints from the current pose, and for the sweep the posed limbs into `scratch` (a scratch
 * of the instance's asset; may be null for LBS and DQS). */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_update(sweepskin_instance* instance,
                                                           sweepskin_scratch* scratch);
/* World-space vertices [first, first + count) into `buffer` (`size` bytes) as the instance's
 * vertex format places them, from the last update (`scratch` the one it wrote; may be null
 * for LBS and DQS). Ranges on threads write exactly what one call over every vertex writes.
 * The whole range is checked against `size` before anything is written. */
SWEEPSKIN_C_API sweepskin_status sweepskin_instance_deform(const sweepskin_instance* instance,
                                                           const sweepskin_scratch* scratch,
                                                           void* buffer, size_t size, size_t first,
                                                           size_t count);

/* ---- GPU (GL 4.3 compute, in the caller's context) ---- */

typedef struct sweepskin_gpu_deformer sweepskin_gpu_deformer;

typedef struct sweepskin_gpu_desc {
    size_t struct_size;
    int32_t tangents; /* non-zero: records carry tangents too (stride 40); default 0 */
} sweepskin_gpu_desc;
SWEEPSKIN_C_API void sweepskin_gpu_desc_init(sweepskin_gpu_desc* desc);

/* A deformer of `asset`'s characters in the GL 4.3 context current on this thread, which it
 * never creates; `desc` may be null. Destroy it while that context is current. Its output is
 * its own GL buffer until sweepskin_gpu_deformer_bind_output names one of the caller's: one
 * record per vertex, position at byte 0, normal at 12, with tangents the tangent at 24. */
SWEEPSKIN_C_API sweepskin_status sweepskin_gpu_deformer_create(const sweepskin_asset* asset,
                                                               const sweepskin_gpu_desc* desc,
                                                               sweepskin_gpu_deformer** out);
SWEEPSKIN_C_API sweepskin_status sweepskin_gpu_deformer_destroy(sweepskin_gpu_deformer* gpu);
/* Writes the output into the caller's GL buffer `buffer` from byte `offset`, records `stride`
 * bytes apart (multiples of 4, stride at least the record's); 0 returns to the own buffer. The
 * buffer must hold vertex_count records from offset and keep its size while bound. */
SWEEPSKIN_C_API sweepskin_status sweepskin_gpu_deformer_bind_output(sweepskin_gpu_deformer* gpu,
                                                                    uint32_t buffer, size_t offset,
                                                                    size_t stride);
/* The deformer's own output buffer (a GL buffer name) and its record's stride in bytes. */
SWEEPSKIN_C_API sweepskin_status sweepskin_gpu_deformer_output(const sweepskin_gpu_deformer* gpu,
                                                               uint32_t* buffer, size_t* stride);
/* Deforms every vertex of `instance` (after sweepskin_instance_update; `scratch` the one it
 * wrote, may be null for LBS and DQS) as its deformer says, into the output; ends with a memory
 * barrier, so the output can be drawn at once. */
SWEEPSKIN_C_API sweepskin_status sweepskin_gpu_deformer_update(sweepskin_gpu_deformer* gpu,
                                                               const sweepskin_instance* instance,
                                                               const sweepskin_scratch* scratch);

#ifdef __cplusplus
} /* extern "C" */

#include <memory>

/* C++ conveniences: owning pointers that destroy their handle. */
namespace sweepskin_c {
struct Destroy {
    void operator()(sweepskin_asset* a) const { sweepskin_asset_destroy(a); }
    void operator()(sweepskin_instance* i) const { sweepskin_instance_destroy(i); }
    void operator()(sweepskin_scratch* s) const { sweepskin_scratch_destroy(s); }
    void operator()(sweepskin_gpu_deformer* g) const { sweepskin_gpu_deformer_destroy(g); }
};
template <typename Handle>
using Owned = std::unique_ptr<Handle, Destroy>;
}  // namespace sweepskin_c
#endif

#endif /* SWEEPSKIN_SWEEPSKIN_H */
