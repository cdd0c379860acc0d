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
using sweepskin::bench::FramePool;
using sweepskin::bench::mannequiny;

// The sweep as a character gets it by default (keeping its limbs' volume), and without its volume
// pass, which shows what the pass costs.
enum class Mode { linear, dual_quaternion, sweep, sweep_without_volume };

bool sweeps(Mode mode) {
    return mode == Mode::sweep || mode == Mode::sweep_without_volume;
}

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

// One character's pose, sweep shape and output buffers (all its primitives, one after another).
// Its posed limbs last one frame, so the sweep deforms the crowd through one SweepState per
// thread, as an engine would: each character's own table would go out to memory and back every
// frame (25 KB against the outputs' 97 KB a synthetic character: its 250-character crowd's median
// frame took 1.11 x LBS's with a state per character, 1.02 x with one per thread).
struct Character {
    sweepskin::ScenePose pose;
    sweepskin::SweepShape shape;
    std::vector<glm::vec3> scratch_p, scratch_n, positions, normals;
    float time = 0.0f;
};

std::vector<Character> make_crowd(const Asset& a, size_t count, Mode mode) {
    std::vector<Character> crowd(count);
    size_t largest = 0;
    for (const sweepskin::Mesh& m : a.asset.scene.meshes)
        for (const sweepskin::Primitive& p : m.primitives)
            largest = std::max(largest, p.positions.size());
    for (size_t i = 0; i < count; ++i) {
        Character& c = crowd[i];
        c.pose = sweepskin::make_pose(a.asset.scene);
        // Only dual quaternion skinning pays for converting the joints.
        c.pose.dual_quaternions = mode == Mode::dual_quaternion;
        c.shape = sweepskin::make_sweep_shape(a.asset);
        c.shape.keep_volume = mode != Mode::sweep_without_volume;
        c.scratch_p.resize(largest), c.scratch_n.resize(largest);
        c.positions.resize(a.vertices), c.normals.resize(a.vertices);
        c.time = a.walk ? a.walk->start + a.walk->duration * float(i) / float(count)  // out of step
                        : float(i);
    }
    return crowd;
}

void frame(const Asset& a, Character& c, Mode mode, sweepskin::SweepState& sweep) {
    const sweepskin::Scene& scene = a.asset.scene;
    if (a.walk) {
        sweepskin::sample(*a.walk, c.time, c.pose.locals, c.pose.weights);
    } else {  // elbows and knees between 0 and 120 degrees
        sweepskin::set_bind_pose(scene, c.pose);
        const float degrees = 60.0f * (1.0f - std::cos(c.time));
        for (int32_t joint : a.bent)
            c.pose.locals[joint].rotation *=
                glm::angleAxis(glm::radians(degrees), glm::vec3(0.0f, 0.0f, 1.0f));
    }
    sweepskin::update_matrices(scene, c.pose);
    if (sweeps(mode)) sweepskin::update_sweep(a.asset, a.rig, c.pose, c.shape, sweep);
    size_t first = 0;
    for (size_t i = 0; i < scene.instances.size(); ++i)
        for (size_t p = 0; p < scene.meshes[scene.instances[i].mesh].primitives.size(); ++p) {
            const size_t n = scene.meshes[scene.instances[i].mesh].primitives[p].positions.size();
            const sweepskin::VertexOutput op{&c.positions[first].x}, on{&c.normals[first].x};
            if (sweeps(mode))
                sweepskin::deform_primitive_sweep(a.asset, a.rig, c.pose, sweep, i, p, op, on);
            else
                sweepskin::deform_primitive(
                    scene, c.pose, i, p, {c.scratch_p.data(), n}, {c.scratch_n.data(), n}, op, on,
                    mode == Mode::dual_quaternion ? sweepskin::Skinning::dual_quaternion
                                                  : sweepskin::Skinning::linear);
            first += n;
        }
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
    static std::tuple<const Asset*, size_t, Mode> made;
    static std::vector<Character> crowd;
    const bool fresh = made != std::make_tuple(a, size_t(state.range(0)), mode);
    if (fresh)
        crowd = make_crowd(*a, size_t(state.range(0)), mode),
        made = std::make_tuple(a, size_t(state.range(0)), mode);
    const unsigned threads =
        all_threads
            ? std::max(1u, std::min(std::thread::hardware_concurrency(), unsigned(crowd.size())))
            : 1u;
    FramePool pool(threads);
    std::vector<sweepskin::SweepState> sweeps(threads, sweepskin::make_sweep_state(a->asset));
    const std::function<void(unsigned)> task = [&](unsigned t) {
        for (size_t i = t; i < crowd.size(); i += threads) frame(*a, crowd[i], mode, sweeps[t]);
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
    Character c = make_crowd(*a, 1, Mode::sweep)[0];
    sweepskin::SweepState sweep = sweepskin::make_sweep_state(a->asset);
    frame(*a, c, Mode::sweep, sweep);
    for (auto _ : state) {
        sweepskin::update_sweep(a->asset, a->rig, c.pose, c.shape, sweep);
        benchmark::DoNotOptimize(sweep.sections.data());
        benchmark::ClobberMemory();
    }
    state.counters["sections"] = double(sweep.sections.size());
}

// An edit of one limb's detail (set_detail with one level's weight changed, as the viewer's
// keys do): its lattices re-evaluated through OpenSubdiv's patch tables and its vertices redrawn.
// Not per frame; on its own copy of the rig, since the edit writes it.
void detail_edit(benchmark::State& state, const Asset* a) {
    if (!a || a->asset.limbs.empty()) {
        state.SkipWithError("cannot load or bake the character");
        return;
    }
    sweepskin::SweepRig rig = a->rig;
    std::vector<float> weights(16, 1.0f);
    std::string error;
    for (auto _ : state) {
        weights[1] = weights[1] == 1.0f ? 0.5f : 1.0f;
        if (!sweepskin::set_detail(a->asset, rig, 0, weights, 1.0f, &error)) {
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
    const std::pair<const char*, Mode> modes[] = {{"LinearBlend", Mode::linear},
                                                  {"DualQuaternion", Mode::dual_quaternion},
                                                  {"Sweep", Mode::sweep},
                                                  {"SweepNoVolume", Mode::sweep_without_volume}};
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
