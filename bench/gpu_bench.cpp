// Per-frame cost of the GL compute deformer (gpu::ComputeDeformer) on baked mannequiny: linear
// blend and dual quaternion skinning and the sweep, for one character and for crowds of 10 and 100
// (one compute deformer per character, all made from one asset: about 100k and 1M vertices), and
// one edit of a limb's detail.
//
// The reported time is the GPU's: GL timestamps (glQueryCounter) around one frame's update()
// calls, so it covers the per-frame uploads and the dispatches as the GPU executes them. The CPU's
// side is the `update_cpu_us` counter: the wall time spent inside those calls (uploads, dispatch
// submission), which a real driver overlaps with the GPU's work. Poses are made once, outside the
// timed loop; sampling and update_matrices/update_sweep are what sweep_bench measures. Without an
// OpenGL 4.3 context every benchmark skips and says why. On Mesa's llvmpipe the "GPU" is the CPU,
// so the numbers there only show that the benchmark runs. scripts/bench_table.sh prints the
// medians.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "baked_character.h"
#include "sweepskin/gpu/context.h"
#include "sweepskin/gpu/deformer.h"

namespace {

using sweepskin::bench::BakedCharacter;
namespace gpu = sweepskin::gpu;

// The headless context, created on first use and current on the benchmark thread for the whole
// run; null with the reason when none can be made.
const gpu::Context* context(std::string* reason) {
    static std::string error;
    static const gpu::Context* shared = [] {
        auto* c = new gpu::Context;  // never freed: the crowd's GL objects live until exit
        if (gpu::Context::create(c, &error)) return c;
        delete c;
        return static_cast<gpu::Context*>(nullptr);
    }();
    *reason = error;
    return shared;
}

constexpr size_t kLargestCrowd = 100;  // the crowds' poses are spread over this many

struct GpuCharacter {
    sweepskin::Character character;
    sweepskin::SweepStatePtr frame;
    gpu::ComputeDeformer deformer;
};

// The first `count` characters of a crowd kept across benchmarks, since each deformer compiles
// its kernels and uploads the asset. Each stands at its own time of the walk, with its dual
// quaternions and sweep state ready, so one pose serves every mode. Null with `error` on failure.
std::vector<GpuCharacter>* crowd(const BakedCharacter& a, size_t count, std::string* error) {
    static std::vector<GpuCharacter> characters;
    const sweepskin::Scene& scene = a.asset.scene;
    characters.reserve(count);
    while (characters.size() < count) {
        GpuCharacter c;
        if (!gpu::ComputeDeformer::create(a.asset, *a.rig, &c.deformer, error) ||
            !sweepskin::make_character(a.asset, a.rig, sweepskin::Deformer::sweep, &c.character,
                                       error))
            return nullptr;
        const float phase = float(characters.size()) / float(kLargestCrowd);  // out of step
        sweepskin::pose_clip(c.character, scene.find_clip(a.walk->name),
                             a.walk->start + a.walk->duration * phase);
        c.frame = sweepskin::make_sweep_state(a.asset);
        sweepskin::update_character(c.character, c.frame.get());
        // The dual quaternions too, for the dqs benchmark.
        c.character.pose.dual_quaternions = true;
        sweepskin::update_matrices(scene, c.character.pose);
        characters.push_back(std::move(c));
    }
    return &characters;
}

void gpu_frames(benchmark::State& state, sweepskin::Deformer deformer) {
    std::string error;
    const gpu::Context* gl = context(&error);
    if (!gl) {
        state.SkipWithError(("no OpenGL 4.3 context: " + error).c_str());
        return;
    }
    const BakedCharacter* a = sweepskin::bench::mannequiny();
    if (!a) {
        state.SkipWithError("cannot load or bake mannequiny.glb");
        return;
    }
    const size_t count = size_t(state.range(0));
    std::vector<GpuCharacter>* characters = crowd(*a, count, &error);
    if (!characters) {
        state.SkipWithError(("the GPU deformer cannot be set up: " + error).c_str());
        return;
    }
    // Timestamps rather than a GL_TIME_ELAPSED query: Mesa's llvmpipe leaves compute out of the
    // latter (it reports 1 ns for any frame) but stamps the former in command order.
    GLuint stamps[2] = {};
    glGenQueries(2, stamps);
    bool ok = true;
    double cpu_seconds = 0.0, gpu_seconds = 0.0;
    for (auto _ : state) {
        const auto start = std::chrono::steady_clock::now();
        glQueryCounter(stamps[0], GL_TIMESTAMP);
        for (size_t i = 0; i < count; ++i) {
            GpuCharacter& c = (*characters)[i];
            c.character.deformer = deformer;
            ok &= c.deformer.update(c.character, c.frame.get());
        }
        glQueryCounter(stamps[1], GL_TIMESTAMP);
        cpu_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        GLuint64 begin = 0, end = 0;  // nanoseconds; reading them waits for the GPU
        glGetQueryObjectui64v(stamps[0], GL_QUERY_RESULT, &begin);
        glGetQueryObjectui64v(stamps[1], GL_QUERY_RESULT, &end);
        if (end <= begin) {  // a timer that does not move would make the benchmark run forever
            state.SkipWithError("the GL timestamps do not advance over a frame");
            break;
        }
        const double seconds = double(end - begin) * 1e-9;
        state.SetIterationTime(seconds);
        gpu_seconds += seconds;
    }
    glDeleteQueries(2, stamps);
    if (state.error_occurred()) return;
    if (!ok || glGetError() != GL_NO_ERROR) {
        state.SkipWithError("the GPU deformer refused a frame or GL reported an error");
        return;
    }
    const double vertices = double(a->vertices * count);
    const double frames = double(state.iterations());
    state.counters["vertices"] = vertices;
    // By hand: Counter::kIsRate would divide by the CPU time, not by the GPU's.
    state.counters["vertices/s"] = gpu_seconds > 0.0 ? vertices * frames / gpu_seconds : 0.0;
    state.counters["update_cpu_us"] = cpu_seconds / frames * 1e6;
    state.SetLabel(gl->description());  // which GPU (or llvmpipe) the numbers are from
}

void BM_GpuCrowd_LinearBlend(benchmark::State& s) {
    gpu_frames(s, sweepskin::Deformer::lbs);
}
void BM_GpuCrowd_DualQuaternion(benchmark::State& s) {
    gpu_frames(s, sweepskin::Deformer::dqs);
}
void BM_GpuCrowd_Sweep(benchmark::State& s) {
    gpu_frames(s, sweepskin::Deformer::sweep);
}
// One character and crowds of 10 and 100, GPU time in microseconds.
void crowds(benchmark::internal::Benchmark* b) {
    b->Arg(1)->Arg(10)->Arg(kLargestCrowd)->Unit(benchmark::kMicrosecond)->UseManualTime();
}
BENCHMARK(BM_GpuCrowd_LinearBlend)->Apply(crowds);
BENCHMARK(BM_GpuCrowd_DualQuaternion)->Apply(crowds);
BENCHMARK(BM_GpuCrowd_Sweep)->Apply(crowds);

// One edit of a limb's detail on the GPU (update_detail: its lattices re-evaluated by OpenSubdiv's
// GL compute evaluator), wall time until the GPU is done; the CPU rig's set_detail, which gives
// the weights, is timed by sweep_bench's BM_<character>DetailEdit and left out here.
void BM_GpuDetailEdit(benchmark::State& state) {
    std::string error;
    if (!context(&error)) {
        state.SkipWithError(("no OpenGL 4.3 context: " + error).c_str());
        return;
    }
    const BakedCharacter* a = sweepskin::bench::mannequiny();
    std::vector<GpuCharacter>* characters = a ? crowd(*a, 1, &error) : nullptr;
    if (!characters) {
        state.SkipWithError(("the GPU deformer cannot be set up: " + error).c_str());
        return;
    }
    // Its own rig, since the edit writes it.
    const std::shared_ptr<sweepskin::SweepRig> own = sweepskin::make_sweep_rig(a->asset, &error);
    if (!own) {
        state.SkipWithError(error.c_str());
        return;
    }
    sweepskin::SweepRig& rig = *own;
    std::vector<float> weights(16, 1.0f);
    for (auto _ : state) {
        state.PauseTiming();
        weights[1] = weights[1] == 1.0f ? 0.5f : 1.0f;
        const bool set = sweepskin::set_detail(a->asset, rig, 0, weights, 1.0f, &error);
        glFinish();
        state.ResumeTiming();
        if (!set || !characters->front().deformer.update_detail(a->asset, rig, 0, &error)) {
            state.SkipWithError(error.c_str());
            return;
        }
        glFinish();
    }
    state.counters["limb vertices"] = double(a->asset.limbs[0].vertices.size());
    state.SetLabel(context(&error)->description());
}
BENCHMARK(BM_GpuDetailEdit)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
