// Per-frame CPU cost of the sweep deformer against linear blend and dual quaternion skinning on
// the same baked character: one frame per character (sample the clip, joint matrices, for the
// sweep its section table, then every primitive deformed), for one character and for crowds
// sharing one asset, on one thread (CPU time) and split across all hardware threads by character
// (wall-clock time). Two characters: mannequiny playing its walk (10,366 vertices, 18 % on limbs;
// crowds of 10 and 100: about 100k and 1M vertices), and the tests' synthetic humanoid, nearly all
// limbs, bending its elbows and knees (crowds of 25 and 250: about 100k and 1M vertices), which
// shows the sweep's own per-vertex cost. scripts/bench_table.sh prints the medians as a table with
// the ratios to LBS.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <thread>
#include <tuple>

#include "baked_character.h"
#include "frame_pool.h"

#if defined(SWEEPSKIN_BENCH_SYNTHETIC)
#include <glm/gtc/quaternion.hpp>

#include "synthetic_character.h"
#endif

namespace {

using Asset = sweepskin::bench::BakedCharacter;
using sweepskin::bench::mannequiny;
using sweepskin::engine_loop::FramePool;

// How a crowd is deformed: by one of the deformers, the sweep also without its volume pass,
// which shows what the pass costs.
struct Mode {
    sweepskin::Deformer deformer;
    bool keep_volume = true;
    bool operator!=(const Mode& o) const {
        return deformer != o.deformer || keep_volume != o.keep_volume;
    }
};

#if defined(SWEEPSKIN_BENCH_SYNTHETIC)
// The tests' synthetic humanoid, bending its elbows and knees.
const Asset* synthetic() {
    static const Asset* shared = [] {
        Asset* a = sweepskin::bench::bake_character(sweepskin::testing::make_character());
        if (a)
            for (const auto& limb : sweepskin::testing::blender_names().limbs)
                a->bent.push_back(a->asset.scene.skeleton.find(limb[1]));
        return a;
    }();
    return shared;
}
#endif

// One character of a crowd and its output buffer (all its positions, then all its normals).
// Its posed limbs last one frame, so the sweep deforms the crowd through one SweepState per
// thread, as an engine would: each character's own table would go out to memory and back every
// frame (25 KB against the outputs' 97 KB a synthetic character: its 250-character crowd's median
// frame took 1.11 x LBS's with a state per character, 1.02 x with one per thread).
struct CrowdMember {
    sweepskin::Character character;
    std::vector<glm::vec3> output;
    float time = 0.0f;
};

std::vector<CrowdMember> make_crowd(const Asset& a, size_t count, Mode mode) {
    std::vector<CrowdMember> crowd(count);
    std::string error;
    for (size_t i = 0; i < count; ++i) {
        CrowdMember& c = crowd[i];
        sweepskin::make_character(a.asset, a.rig, mode.deformer, &c.character, &error);
        c.character.shape.keep_volume = mode.keep_volume;
        c.output.resize(2 * a.vertices);
        c.time = a.walk ? a.walk->start + a.walk->duration * float(i) / float(count)  // out of step
                        : float(i);
    }
    return crowd;
}

void frame(const Asset& a, CrowdMember& c, sweepskin::SweepState& sweep) {
    sweepskin::ScenePose& pose = c.character.pose;
    if (a.walk) {
        sweepskin::sample(*a.walk, c.time, pose.locals, pose.weights);
    } else {  // elbows and knees between 0 and 120 degrees
        sweepskin::set_bind_pose(a.asset.scene, pose);
        const float degrees = 60.0f * (1.0f - std::cos(c.time));
        for (int32_t joint : a.bent)
            pose.locals[joint].rotation *=
                glm::angleAxis(glm::radians(degrees), glm::vec3(0.0f, 0.0f, 1.0f));
    }
    sweepskin::update_character(c.character, &sweep);
    sweepskin::deform_character(c.character, &sweep, a.layout, c.output.data(),
                                c.output.size() * sizeof(glm::vec3));
    c.time += 1.0f / 60.0f;
    if (a.walk && c.time > a.walk->start + a.walk->duration) c.time = a.walk->start;
}

void crowd_frames(benchmark::State& state, const Asset* a, Mode mode, bool all_threads) {
    if (!a) {
        state.SkipWithError("cannot load or bake the character");
        return;
    }
    // The crowd outlives a repetition, as characters outlive frames: made again (and warmed up
    // below) only when another benchmark ran in between, so that a repetition measures frames
    // and not a character's first frame, which works out its limbs' rest volumes once.
    static const Asset* made_of = nullptr;
    static Mode made_for{};
    static std::vector<CrowdMember> crowd;
    const bool fresh = made_of != a || made_for != mode || crowd.size() != size_t(state.range(0));
    if (fresh) crowd = make_crowd(*a, size_t(state.range(0)), mode), made_of = a, made_for = mode;
    const unsigned threads =
        all_threads
            ? std::max(1u, std::min(std::thread::hardware_concurrency(), unsigned(crowd.size())))
            : 1u;
    FramePool pool(threads);
    std::vector<sweepskin::SweepStatePtr> sweeps;
    for (unsigned t = 0; t < threads; ++t) sweeps.push_back(sweepskin::make_sweep_state(a->asset));
    const std::function<void(unsigned)> task = [&](unsigned t) {
        for (size_t i = t; i < crowd.size(); i += threads) frame(*a, crowd[i], *sweeps[t]);
    };
    if (fresh) pool.run(task);
    for (auto _ : state) {
        pool.run(task);
        benchmark::ClobberMemory();
    }
    state.counters["threads"] = double(threads);
    state.counters["vertices"] = double(a->vertices * crowd.size());
    state.counters["vertices/s"] =
        benchmark::Counter(double(state.iterations()) * double(a->vertices * crowd.size()),
                           benchmark::Counter::kIsRate);
}

// The per-character part of a sweep frame that does not depend on the vertex count: posing each
// limb and its table of sections (update_sweep), after the joints (update_matrices, not timed).
void section_tables(benchmark::State& state, const Asset* a) {
    if (!a) {
        state.SkipWithError("cannot load or bake the character");
        return;
    }
    CrowdMember c = make_crowd(*a, 1, {sweepskin::Deformer::sweep})[0];
    const sweepskin::SweepStatePtr sweep = sweepskin::make_sweep_state(a->asset);
    frame(*a, c, *sweep);
    for (auto _ : state) {
        sweepskin::update_sweep(a->asset, *a->rig, c.character.pose, c.character.shape, *sweep);
        benchmark::DoNotOptimize(sweepskin::posed_limbs(*sweep).data);
        benchmark::ClobberMemory();
    }
    state.counters["limbs"] = double(a->asset.limbs.size());
}

// An edit of one limb's detail (set_detail with one level's weight changed, as the viewer's
// keys do): its lattices re-evaluated through OpenSubdiv's patch tables and its vertices redrawn.
// Not per frame; on its own copy of the rig, since the edit writes it.
void detail_edit(benchmark::State& state, const Asset* a) {
    if (!a || a->asset.limbs.empty()) {
        state.SkipWithError("cannot load or bake the character");
        return;
    }
    std::string error;
    const std::shared_ptr<sweepskin::SweepRig> rig = sweepskin::make_sweep_rig(a->asset, &error);
    std::vector<float> weights(16, 1.0f);
    for (auto _ : state) {
        weights[1] = weights[1] == 1.0f ? 0.5f : 1.0f;
        if (!rig || !sweepskin::set_detail(a->asset, *rig, 0, weights, 1.0f, &error)) {
            state.SkipWithError(error.c_str());
            return;
        }
        benchmark::ClobberMemory();
    }
    state.counters["limb vertices"] = double(a->asset.limbs[0].vertices.size());
}

// BM_<character>Crowd[AllThreads]_<deformer>/<characters>, registered for every character,
// deformer and threading.
const bool registered = [] {
    struct Crowds {
        const char* name;
        const Asset* (*asset)();
        int small, large;  // crowd sizes of about 100k and 1M vertices
    };
    const Crowds characters[] = {
        {"Mannequiny", mannequiny, 10, 100},
#if defined(SWEEPSKIN_BENCH_SYNTHETIC)
        {"Synthetic", synthetic, 25, 250},
#endif
    };
    using sweepskin::Deformer;
    const std::pair<const char*, Mode> modes[] = {{"LinearBlend", {Deformer::lbs}},
                                                  {"DualQuaternion", {Deformer::dqs}},
                                                  {"Sweep", {Deformer::sweep}},
                                                  {"SweepNoVolume", {Deformer::sweep, false}}};
    for (const Crowds& c : characters)
        for (const auto& [mode_name, mode] : modes)
            for (const bool all_threads : {false, true}) {
                const std::string name = std::string("BM_") + c.name +
                                         (all_threads ? "CrowdAllThreads_" : "Crowd_") + mode_name;
                auto* b = benchmark::RegisterBenchmark(
                    name.c_str(), [asset = c.asset, mode = mode, all_threads](benchmark::State& s) {
                        crowd_frames(s, asset(), mode, all_threads);
                    });
                if (!all_threads) b->Arg(1);
                b->Arg(c.small)->Arg(c.large)->Unit(benchmark::kMicrosecond);
                if (all_threads) b->UseRealTime();
            }
    for (const Crowds& c : characters)
        benchmark::RegisterBenchmark(
            (std::string("BM_") + c.name + "SectionTables").c_str(),
            [asset = c.asset](benchmark::State& s) { section_tables(s, asset()); })
            ->Unit(benchmark::kMicrosecond);
    for (const Crowds& c : characters)
        benchmark::RegisterBenchmark(
            (std::string("BM_") + c.name + "DetailEdit").c_str(),
            [asset = c.asset](benchmark::State& s) { detail_edit(s, asset()); })
            ->Unit(benchmark::kMicrosecond);
    return true;
}();

}  // namespace
