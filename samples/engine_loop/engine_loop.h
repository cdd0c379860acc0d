// The loop of sweepskin-engine-loop, as a game's update runs it: a crowd of characters over shared
// baked assets, each playing a clip at its own phase and speed, stepped at a fixed 60 Hz into one
// interleaved vertex buffer that the crowd owns (kStride-byte records: position at byte 0, normal
// at 12, the mesh's uv at kUvOffset, which no step touches; character after character from its
// first_vertex). Near characters are swept and far ones skinned (Mode::mixed).
//
// CPU backend: a persistent pool of Options::threads threads splits the crowd's vertices into
// even ranges; a character inside one range is posed, updated and deformed by its thread through
// the thread's SweepState, one that straddles ranges is posed first into its own state, then each
// thread deforms its part. GPU backend: the pool poses every character, then one
// gpu::ComputeDeformer per character writes it into one GL buffer at its offset
// (bind_output). step() allocates nothing, throws nothing and takes only the pool's lock.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "frame_pool.h"
#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/gpu/deformer.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::engine_loop {

constexpr size_t kStride = 32;  // position, normal, uv
constexpr size_t kNormalOffset = 12;
constexpr size_t kUvOffset = 24;
constexpr float kStep = 1.0f / 60.0f;  // seconds a step

enum class Mode { sweep, lbs, dqs, mixed };  // mixed: near sweep, far LBS
enum class Backend { cpu, gpu };

struct Options {
    size_t characters = 100;
    unsigned threads = 1;
    Mode mode = Mode::mixed;
    Backend backend = Backend::cpu;
    bool keep_volume = true;  // the sweep's volume pass
    float near = 5.0f;        // mixed: swept within this many character heights of the camera
    uint32_t seed = 1;        // of the clips, phases and speeds
};

// A baked asset and the rig that all its characters share.
struct CrowdAsset {
    std::string name;  // its file's
    SweepAsset asset;
    std::shared_ptr<const SweepRig> rig;
};

// A .sweep asset, or a glTF character baked with the default options. False with one sentence
// naming the file.
bool load_crowd_asset(const std::string& path, CrowdAsset* out, std::string* error);

class Crowd {
  public:
    struct Member {
        size_t asset = 0;  // index in the crowd's assets
        Character character;
        int32_t clip = -1;           // -1: the stored pose (an asset without clips)
        float phase = 0, speed = 1;  // clip seconds at step 0, clip seconds per second
        float distance = 0;          // from the camera, in character heights
        size_t first_vertex = 0;     // its first record in the vertex buffer
        float time = 0;              // the clip time it was last posed at
    };

    // Characters of `assets` in turn on a grid before the camera, their uvs in the vertex buffer.
    // The GPU backend needs a current GL 4.3 context, on which step() must then run. Null with one
    // sentence in `error`. The assets must outlive the crowd.
    static std::unique_ptr<Crowd> create(const std::vector<const CrowdAsset*>& assets,
                                         const Options& options, std::string* error);
    ~Crowd();

    // Poses every character at step_count() / 60 s and deforms it into the vertex buffer (GPU:
    // dispatched and flushed; finish() waits for it).
    void step();
    void finish() const;

    size_t step_count() const { return steps_; }
    size_t vertex_count() const { return vertex_count_; }
    const std::vector<Member>& members() const { return members_; }
    const std::vector<const CrowdAsset*>& assets() const { return assets_; }
    const Options& options() const { return options_; }
    // The CPU backend's vertex buffer (vertex_count() records); the GPU's starts as this.
    const std::vector<float>& vertices() const { return vertices_; }
    uint32_t gl_buffer() const { return gl_buffer_; }  // the GPU backend's, else 0

  private:
    struct Range {  // what one thread deforms of a member
        size_t member, first, count;
        bool whole;  // posed by this thread too, through its own SweepState
    };
    Crowd(unsigned threads) : pool_(threads) {}
    void pose(Member& m);
    void deform(const Member& m, const SweepState* frame, size_t first, size_t count);
    void pose_straddling(unsigned thread);
    void deform_ranges(unsigned thread);
    void pose_all(unsigned thread);

    Options options_;
    std::vector<const CrowdAsset*> assets_;
    std::vector<std::vector<OutputPrimitive>> layouts_;  // per asset, from its first vertex
    std::vector<Member> members_;
    size_t vertex_count_ = 0, steps_ = 0;
    std::vector<float> vertices_;
    FramePool pool_;
    std::vector<SweepStatePtr> thread_frames_;  // per thread, per asset
    std::vector<SweepStatePtr> member_frames_;  // straddling members' (all with the GPU), or null
    std::vector<std::vector<Range>> ranges_;    // per thread
    std::vector<std::vector<size_t>> straddling_;  // per thread: the members it poses first
    bool straddles_ = false;                       // any member does
    std::function<void(unsigned)> pose_straddling_, deform_ranges_, pose_all_;
    std::vector<gpu::ComputeDeformer> deformers_;  // per member, GPU backend
    uint32_t gl_buffer_ = 0;
};

}  // namespace sweepskin::engine_loop
