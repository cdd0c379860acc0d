// Per-frame CPU cost of linear blend skinning (the baseline every deformer is compared with):
// a synthetic crowd mesh with 4 influences, positions + normals, on one thread (CPU time) and
// split across all hardware threads (wall-clock time), and a real character's frame.
// Run: build/bench/sweepskin_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "frame_pool.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/scene.h"
#include "sweepskin/skinning.h"

namespace {

using sweepskin::engine_loop::FramePool;

struct Crowd {
    std::vector<glm::mat4> joints;
    std::vector<uint16_t> indices;
    std::vector<float> weights;
    std::vector<glm::vec3> positions, normals, out_positions, out_normals;
};

Crowd make_crowd(size_t vertices) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1, 1);
    Crowd c;
    for (int j = 0; j < 64; ++j)
        c.joints.push_back(
            glm::rotate(glm::translate(glm::mat4(1), glm::vec3(u(rng), u(rng), u(rng))), u(rng),
                        glm::normalize(glm::vec3(u(rng), u(rng), 1.0f))));
    for (size_t v = 0; v < vertices; ++v) {
        c.positions.push_back({u(rng), u(rng), u(rng)});
        c.normals.push_back(glm::normalize(glm::vec3(u(rng), u(rng), 1.0f)));
        // Neighbouring vertices share joints, as in real meshes.
        const uint16_t base = uint16_t((v / 256) % 60);
        for (uint16_t k = 0; k < 4; ++k) c.indices.push_back(uint16_t(base + k));
        c.weights.insert(c.weights.end(), {0.4f, 0.3f, 0.2f, 0.1f});
    }
    c.out_positions.resize(vertices);
    c.out_normals.resize(vertices);
    return c;
}

sweepskin::SkinningJob crowd_job(Crowd& c) {
    sweepskin::SkinningJob job;
    job.joint_matrices = c.joints;
    job.influences = 4;
    job.joint_indices = c.indices;
    job.joint_weights = c.weights;
    job.vertex_count = c.positions.size();
    job.in_positions = {&c.positions[0].x};
    job.in_normals = {&c.normals[0].x};
    job.out_positions = {&c.out_positions[0].x};
    job.out_normals = {&c.out_normals[0].x};
    return job;
}

void BM_LinearBlendSkinning(benchmark::State& state) {
    Crowd c = make_crowd(size_t(state.range(0)));
    const sweepskin::SkinningJob job = crowd_job(c);
    for (auto _ : state) {
        job.run();
        benchmark::DoNotOptimize(c.out_positions.data());
        benchmark::ClobberMemory();
    }
    state.counters["vertices/s"] = benchmark::Counter(
        double(state.iterations()) * double(job.vertex_count), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LinearBlendSkinning)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// The crowd split into hardware_concurrency() vertex ranges, each its own job with offset streams
// and weight spans (skinning.h). Wall-clock time: the rate is what a frame gets from all cores.
void BM_LinearBlendSkinningAllThreads(benchmark::State& state) {
    Crowd c = make_crowd(size_t(state.range(0)));
    const sweepskin::SkinningJob whole = crowd_job(c);
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<sweepskin::SkinningJob> parts;
    const size_t per = (whole.vertex_count + threads - 1) / threads;
    for (size_t begin = 0; begin < whole.vertex_count; begin += per) {
        const size_t count = std::min(per, whole.vertex_count - begin);
        sweepskin::SkinningJob part = whole;
        part.vertex_count = count;
        part.joint_indices =
            whole.joint_indices.subspan(begin * whole.influences, count * whole.influences);
        part.joint_weights =
            whole.joint_weights.subspan(begin * whole.influences, count * whole.influences);
        part.in_positions.data += 3 * begin;
        part.in_normals.data += 3 * begin;
        part.out_positions.data += 3 * begin;
        part.out_normals.data += 3 * begin;
        parts.push_back(part);
    }
    FramePool pool(unsigned(parts.size()));
    const std::function<void(unsigned)> task = [&parts](unsigned i) { parts[i].run(); };
    for (auto _ : state) {
        pool.run(task);
        benchmark::DoNotOptimize(c.out_positions.data());
        benchmark::ClobberMemory();
    }
    state.counters["threads"] = double(parts.size());
    state.counters["vertices/s"] = benchmark::Counter(
        double(state.iterations()) * double(whole.vertex_count), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LinearBlendSkinningAllThreads)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One frame of mannequiny's walk: sample, matrices, morph + skin every primitive.
void BM_MannequinyWalkFrame(benchmark::State& state) {
    sweepskin::Scene scene;
    std::string error;
    if (!sweepskin::gltf::load(SWEEPSKIN_BENCH_DATA "/mannequiny.glb", &scene, &error)) {
        state.SkipWithError(error.c_str());
        return;
    }
    sweepskin::SweepAsset skinned;
    skinned.scene = std::move(scene);
    sweepskin::Character character;
    sweepskin::make_character(skinned, nullptr, sweepskin::Deformer::lbs, &character, &error);
    const int32_t walk_clip = skinned.scene.find_clip("walk");
    const sweepskin::Clip& walk = skinned.scene.clips[size_t(walk_clip)];
    const std::vector<sweepskin::OutputPrimitive> layout = sweepskin::planar_layout(skinned.scene);
    const size_t vertices = sweepskin::vertex_count(skinned.scene);
    std::vector<glm::vec3> out(2 * vertices);
    float t = 0.0f;
    for (auto _ : state) {
        sweepskin::sample(walk, t, character.pose.locals, character.pose.weights);
        sweepskin::update_character(character, nullptr);
        sweepskin::deform_character(character, nullptr, layout, out.data(),
                                    out.size() * sizeof(glm::vec3));
        t += 1.0f / 60.0f;
        if (t > walk.start + walk.duration) t = walk.start;
        benchmark::ClobberMemory();
    }
    state.counters["vertices/s"] = benchmark::Counter(double(state.iterations()) * double(vertices),
                                                      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MannequinyWalkFrame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
