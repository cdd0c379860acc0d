// The engine loop of samples/engine_loop (engine_loop.h), step for step as sweepskin-engine-loop
// runs it: 100 mannequinys (1,036,600 vertices) each at its own phase and speed of a clip, posed,
// updated and deformed into the crowd's interleaved vertex buffer (32-byte records) by the worker
// pool over even vertex ranges, on one and on two threads (wall-clock time a step), with every
// character swept (keeping volume, and without the volume pass), skinned (LBS) or mixed (the 24
// nearest swept, the rest LBS). scripts/engine_loop_table.sh prints the medians as a table.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "engine_loop.h"

namespace {

using namespace sweepskin::engine_loop;

const CrowdAsset* mannequiny() {
    static const CrowdAsset* shared = [] {
        auto* a = new CrowdAsset;  // never freed: benchmarks may use it until exit
        std::string error;
        if (load_crowd_asset(SWEEPSKIN_BENCH_DATA "/mannequiny.glb", a, &error)) return a;
        delete a;
        return static_cast<CrowdAsset*>(nullptr);
    }();
    return shared;
}

void engine_loop(benchmark::State& state, Mode mode, bool keep_volume) {
    const CrowdAsset* asset = mannequiny();
    if (!asset) {
        state.SkipWithError("cannot load or bake mannequiny");
        return;
    }
    Options options;
    options.mode = mode, options.keep_volume = keep_volume;
    options.threads = unsigned(state.range(0));
    std::string error;
    const std::unique_ptr<Crowd> crowd = Crowd::create({asset}, options, &error);
    if (!crowd) {
        state.SkipWithError(error.c_str());
        return;
    }
    crowd->step();  // a character's first frame works out its limbs' rest volumes
    for (auto _ : state) {
        crowd->step();
        benchmark::ClobberMemory();
    }
    state.counters["vertices"] = double(crowd->vertex_count());
    state.counters["vertices/s"] = benchmark::Counter(
        double(state.iterations()) * double(crowd->vertex_count()), benchmark::Counter::kIsRate);
}

// BM_EngineLoop_<mode>/<threads>
const bool registered = [] {
    const struct {
        const char* name;
        Mode mode;
        bool keep_volume;
    } modes[] = {{"LinearBlend", Mode::lbs, true},
                 {"Sweep", Mode::sweep, true},
                 {"SweepNoVolume", Mode::sweep, false},
                 {"Mixed", Mode::mixed, true}};
    for (const auto& m : modes)
        benchmark::RegisterBenchmark((std::string("BM_EngineLoop_") + m.name).c_str(),
                                     [mode = m.mode, volume = m.keep_volume](benchmark::State& s) {
                                         engine_loop(s, mode, volume);
                                     })
            ->Arg(1)
            ->Arg(2)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
    return true;
}();

}  // namespace
