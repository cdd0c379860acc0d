// sweepskin-engine-loop: a crowd stepped headless as a game's update steps it (engine_loop.h),
// then its frame times: min, median and 99th percentile, and vertices per second at the median.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine_loop.h"
#include "sweepskin/gpu/context.h"

namespace {

using namespace sweepskin::engine_loop;

struct Args {
    std::vector<std::string> assets = {SWEEPSKIN_SAMPLE_DATA "/mannequiny.glb"};
    Options options;
    size_t frames = 600;
    std::string mode = "mixed", backend = "cpu";
    bool no_volume = false;
};

int fail(const std::string& sentence) {
    std::fprintf(stderr, "sweepskin-engine-loop: %s\n", sentence.c_str());
    return 1;
}

int run(Args& args) {
    Options& options = args.options;
    options.mode = args.mode == "sweep" ? Mode::sweep
                   : args.mode == "lbs" ? Mode::lbs
                   : args.mode == "dqs" ? Mode::dqs
                                        : Mode::mixed;
    options.backend = args.backend == "gpu" ? Backend::gpu : Backend::cpu;
    options.keep_volume = !args.no_volume;
    std::string error;
    sweepskin::gpu::Context context;
    if (options.backend == Backend::gpu && !sweepskin::gpu::Context::create(&context, &error))
        return fail(error);
    std::vector<CrowdAsset> assets(args.assets.size());
    std::vector<const CrowdAsset*> shared;
    for (size_t i = 0; i < assets.size(); ++i) {
        if (!load_crowd_asset(args.assets[i], &assets[i], &error)) return fail(error);
        shared.push_back(&assets[i]);
    }
    std::unique_ptr<Crowd> crowd = Crowd::create(shared, options, &error);
    if (!crowd) return fail(error);

    std::vector<double> seconds(args.frames);
    for (double& s : seconds) {
        const auto start = std::chrono::steady_clock::now();
        crowd->step();
        crowd->finish();
        s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];
    const double p99 = seconds[std::min(seconds.size() - 1, seconds.size() * 99 / 100)];
    size_t swept = 0;
    for (const Crowd::Member& m : crowd->members())
        swept += m.character.deformer == sweepskin::Deformer::sweep;
    std::string names;
    for (const CrowdAsset& a : assets) names += (names.empty() ? "" : ", ") + a.name;
    std::printf(
        "%zu characters of %s: %zu vertices, %zu swept; %s backend, threads: %u, %zu steps\n",
        crowd->members().size(), names.c_str(), crowd->vertex_count(), swept, args.backend.c_str(),
        options.threads, args.frames);
    std::printf("frame time: min %.3f ms, median %.3f ms, p99 %.3f ms; %.1f M vertices/s\n",
                1e3 * seconds.front(), 1e3 * median, 1e3 * p99,
                double(crowd->vertex_count()) / median * 1e-6);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"sweepskin-engine-loop: a crowd of baked characters stepped at 60 Hz, headless"};
    Args args;
    args.options.threads = std::max(1u, std::thread::hardware_concurrency());
    app.add_option("--asset", args.assets,
                   "baked .sweep asset, or a glTF character baked at start (repeat for several; "
                   "default tests/data/mannequiny.glb)")
        ->check(CLI::ExistingFile);
    app.add_option("--characters", args.options.characters, "instances, the assets in turn")
        ->capture_default_str()
        ->check(CLI::Range(size_t(1), size_t(100000)));
    app.add_option("--frames", args.frames, "60 Hz steps to run and time")
        ->capture_default_str()
        ->check(CLI::Range(size_t(1), size_t(1000000)));
    app.add_option("--threads", args.options.threads, "worker pool size (default: the cores)")
        ->check(CLI::Range(1u, 256u));
    app.add_option("--mode", args.mode, "sweep, lbs, dqs, or mixed: near sweep, far LBS")
        ->capture_default_str()
        ->check(CLI::IsMember({"sweep", "lbs", "dqs", "mixed"}));
    app.add_option("--backend", args.backend, "cpu, or gpu: one compute dispatch per character")
        ->capture_default_str()
        ->check(CLI::IsMember({"cpu", "gpu"}));
    app.add_option("--near", args.options.near,
                   "mixed: characters within this many heights of the camera are swept")
        ->capture_default_str()
        ->check(CLI::Range(0.0f, 1000.0f));
    app.add_flag("--no-volume", args.no_volume, "the plain sweep, without its volume pass");
    app.add_option("--seed", args.options.seed, "of the clips, phases and speeds")
        ->capture_default_str();
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    return run(args);
}
