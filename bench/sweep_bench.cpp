// Per-frame CPU cost of the sweep deformer against linear blend and dual quaternion skinning on
// the same baked character: one frame of mannequiny's walk per character (sample the clip, joint
// matrices, for the sweep its section table, then every primitive deformed), for one character
// and for crowds sharing one asset (10 and 100 characters: about 100k and 1M vertices), on one
// thread (CPU time) and split across all hardware threads by character (wall-clock time).
// scripts/bench_table.sh prints the medians as a table with the ratios to LBS.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <thread>

#include "frame_pool.h"
#include "mannequiny.h"

namespace {

using Asset = sweepskin::bench::BakedCharacter;
using sweepskin::bench::FramePool;
using sweepskin::bench::mannequiny;

enum class Mode { linear, dual_quaternion, sweep };

// One character's per-frame state and output buffers (all its primitives, one after another).
struct Character {
    sweepskin::ScenePose pose;
    sweepskin::SweepState state;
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
        c.state = sweepskin::make_sweep_state(a.asset);
        c.scratch_p.resize(largest), c.scratch_n.resize(largest);
        c.positions.resize(a.vertices), c.normals.resize(a.vertices);
        c.time = a.walk->start + a.walk->duration * float(i) / float(count);  // out of step
    }
    return crowd;
}

void frame(const Asset& a, Character& c, Mode mode) {
    const sweepskin::Scene& scene = a.asset.scene;
    sweepskin::sample(*a.walk, c.time, c.pose.locals, c.pose.weights);
    sweepskin::update_matrices(scene, c.pose);
    if (mode == Mode::sweep) sweepskin::update_sweep(a.asset, a.rig, c.pose, c.state);
    size_t first = 0;
    for (size_t i = 0; i < scene.instances.size(); ++i)
        for (size_t p = 0; p < scene.meshes[scene.instances[i].mesh].primitives.size(); ++p) {
            const size_t n = scene.meshes[scene.instances[i].mesh].primitives[p].positions.size();
            const sweepskin::VertexOutput op{&c.positions[first].x}, on{&c.normals[first].x};
            if (mode == Mode::sweep)
                sweepskin::deform_primitive_sweep(a.asset, a.rig, c.pose, c.state, i, p, op, on);
            else
                sweepskin::deform_primitive(
                    scene, c.pose, i, p, {c.scratch_p.data(), n}, {c.scratch_n.data(), n}, op, on,
                    mode == Mode::dual_quaternion ? sweepskin::Skinning::dual_quaternion
                                                  : sweepskin::Skinning::linear);
            first += n;
        }
    c.time += 1.0f / 60.0f;
    if (c.time > a.walk->start + a.walk->duration) c.time = a.walk->start;
}

void crowd_frames(benchmark::State& state, Mode mode, bool all_threads) {
    const Asset* a = mannequiny();
    if (!a) {
        state.SkipWithError("cannot load or bake mannequiny.glb");
        return;
    }
    std::vector<Character> crowd = make_crowd(*a, size_t(state.range(0)), mode);
    const unsigned threads =
        all_threads
            ? std::max(1u, std::min(std::thread::hardware_concurrency(), unsigned(crowd.size())))
            : 1u;
    FramePool pool(threads);
    const std::function<void(unsigned)> task = [&](unsigned t) {
        for (size_t i = t; i < crowd.size(); i += threads) frame(*a, crowd[i], mode);
    };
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

void BM_MannequinyCrowd_LinearBlend(benchmark::State& s) {
    crowd_frames(s, Mode::linear, false);
}
void BM_MannequinyCrowd_DualQuaternion(benchmark::State& s) {
    crowd_frames(s, Mode::dual_quaternion, false);
}
void BM_MannequinyCrowd_Sweep(benchmark::State& s) {
    crowd_frames(s, Mode::sweep, false);
}
void BM_MannequinyCrowdAllThreads_LinearBlend(benchmark::State& s) {
    crowd_frames(s, Mode::linear, true);
}
void BM_MannequinyCrowdAllThreads_DualQuaternion(benchmark::State& s) {
    crowd_frames(s, Mode::dual_quaternion, true);
}
void BM_MannequinyCrowdAllThreads_Sweep(benchmark::State& s) {
    crowd_frames(s, Mode::sweep, true);
}
BENCHMARK(BM_MannequinyCrowd_LinearBlend)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MannequinyCrowd_DualQuaternion)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MannequinyCrowd_Sweep)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MannequinyCrowdAllThreads_LinearBlend)
    ->Arg(10)
    ->Arg(100)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_MannequinyCrowdAllThreads_DualQuaternion)
    ->Arg(10)
    ->Arg(100)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_MannequinyCrowdAllThreads_Sweep)
    ->Arg(10)
    ->Arg(100)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
