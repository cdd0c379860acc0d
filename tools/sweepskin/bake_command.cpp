// `sweepskin bake`: a character to a `.sweep` asset, with a report of the fit.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>

#include <sys/resource.h>
#include <unistd.h>

#include "commands.h"
#include "numbers.h"
#include "scan_file.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/baker/retarget.h"
#include "sweepskin/file_output.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/gltf/sweep_extension.h"

namespace sweepskin::cli {
namespace {

struct BakeArgs {
    std::string input, output, report, rig, clips_from;
    bool exact = false, lattice_only = false, scan = false;
    std::string lattice_fit = "automatic";  // a lattice_fit_name
    baker::BakeOptions options;
};

constexpr baker::LatticeFit kLatticeFits[] = {
    baker::LatticeFit::automatic, baker::LatticeFit::least_squares, baker::LatticeFit::mba};

bool ends_with(const std::string& s, const std::string& end) {
    return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// A .glb output is the input character's own file plus the sweep (gltf/sweep_extension.h): only
// a skinned .glb has the scene and the binary chunk it binds to.
void check_glb_output(const BakeArgs& args, bool scan) {
    if (ends_with(args.input, ".gltf"))
        throw CommandError(args.input +
                           ": a .glb output carries the sweep in the input's binary "
                           "chunk, which a .gltf has not; convert it to .glb first (e.g. "
                           "gltf-pipeline -b) or write a .sweep.");
    if (scan)
        throw CommandError(args.output +
                           ": a .glb output carries the sweep inside the input's "
                           "own skinned glTF character, and " +
                           args.input + " is baked as a scan; write a .sweep.");
    if (!args.clips_from.empty())
        throw CommandError(args.output +
                           ": a .glb output keeps the input's own clips, so "
                           "--clips-from needs a .sweep output.");
}

std::vector<uint8_t> glb_with_sweep(const std::string& input, const SweepAsset& asset) {
    std::ifstream in(input, std::ios::binary);
    const std::vector<uint8_t> glb((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) throw CommandError(input + ": cannot read the file.");
    std::vector<uint8_t> out;
    std::string error;
    if (!gltf::add_sweep_extension(glb, input, asset, &out, &error)) throw CommandError(error);
    return out;
}

// This process's peak resident set so far (Linux reports ru_maxrss in KiB).
size_t peak_resident_bytes() {
    rusage usage{};
    return getrusage(RUSAGE_SELF, &usage) == 0 ? size_t(usage.ru_maxrss) * 1024 : 0;
}

void run_bake(const BakeArgs& args) {
    const bool terminal = isatty(fileno(stderr));
    auto progress = [&](const char* what) {
        if (terminal)
            std::fprintf(stderr, "\r\033[Kbake: %s", what);
        else
            std::fprintf(stderr, "bake: %s\n", what);
    };
    progress("loading");
    Scene scene;
    std::string error;
    std::vector<std::string> warnings;
    // A skinned character bakes as it is; a scan (any other file, --scan, --rig, or a glTF
    // file with neither skin nor clips) gets its skeleton and skin from the detected rig first.
    const bool gltf_file =
        args.input.size() > 4 && (args.input.substr(args.input.size() - 4) == ".glb" ||
                                  args.input.substr(args.input.size() - 5) == ".gltf");
    bool scan = args.scan || !args.rig.empty() || !gltf_file;
    const bool glb_output = ends_with(args.output, ".glb");
    if (glb_output) check_glb_output(args, scan);
    if (!scan) {
        if (!gltf::load(args.input, &scene, &error, &warnings)) throw CommandError(error);
        scan = scene.skins.empty() && scene.clips.empty();  // a static model
        if (glb_output) check_glb_output(args, scan);
    }
    const auto rig_start = std::chrono::steady_clock::now();
    if (scan) {
        progress("rig");
        const ScanRig rig = load_scan_rig(args.input, args.rig);
        if (!baker::make_scan_scene(rig.geometry, rig.rig, &scene, &error))
            throw CommandError(error);
    }
    if (!args.clips_from.empty()) {
        progress("retarget");
        Scene source;
        if (!gltf::load(args.clips_from, &source, &error)) throw CommandError(error);
        if (!baker::retarget_clips(source, &scene, 30.0f, &error)) throw CommandError(error);
    }
    const double rig_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - rig_start).count();
    for (const std::string& w : warnings)
        std::fprintf(stderr, "%swarning: %s\n", terminal ? "\r\033[K" : "", w.c_str());

    baker::BakeOptions options = args.options;
    options.residuals = !args.lattice_only;
    for (const baker::LatticeFit fit : kLatticeFits)
        if (args.lattice_fit == lattice_fit_name(fit)) options.lattice_fit = fit;
    options.progress = progress;
    SweepAsset asset;
    baker::BakeReport report;
    if (!baker::bake(scene, options, &asset, &report, &error)) {
        if (terminal) std::fprintf(stderr, "\r\033[K");
        throw CommandError(error);
    }
    // A scan's reading, feature points, joints and skin come first.
    if (scan) report.stage_seconds.insert(report.stage_seconds.begin(), {"scan_rig", rig_seconds});
    progress("writing");
    const std::vector<uint8_t> bytes =
        glb_output ? glb_with_sweep(args.input, asset) : serialize_asset(asset);
    report.section_bytes = asset_section_sizes(glb_output ? serialize_sweep(asset) : bytes);
    report.peak_memory_bytes = peak_resident_bytes();
    if (terminal) std::fprintf(stderr, "\r\033[K");
    for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    // The table prints the report's numbers too, so a non-finite one stops the bake before
    // anything is written.
    const std::string report_text = baker::report_json(report);
    require_finite_text(report_text, args.report.empty() ? "the bake report" : args.report);
    if (!write_file_atomically(args.output, std::string(bytes.begin(), bytes.end()), &error))
        throw CommandError(error);
    if (!args.report.empty() && !write_file_atomically(args.report, report_text, &error))
        throw CommandError(error);
    std::printf("%s", baker::report_table(report).c_str());
    double total = 0;
    for (const auto& stage : report.stage_seconds) total += stage.second;
    std::printf(
        "wrote %s (%zu bytes, %zu limbs, %zu of %zu vertices on limbs) in %.2f s, peak "
        "memory %.0f MiB\n",
        args.output.c_str(), bytes.size(), asset.limbs.size(), report.limb_vertices,
        report.vertices, total, double(report.peak_memory_bytes) / (1 << 20));
}

}  // namespace

void add_bake_command(CLI::App& app) {
    auto a = std::make_shared<BakeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "bake", "Bake a skinned character into a .sweep asset (sweep limbs + lattices)");
    cmd->add_option("input", a->input,
                    "skinned character (.glb/.gltf) or scan (.obj, .ply, .off, unskinned glTF)")
        ->required();
    cmd->add_option("-o,--out", a->output,
                    "output .sweep file, or .glb: the input .glb with the sweep in its "
                    "SWEEPSKIN_ellipsoidal_sweep extension")
        ->required();
    cmd->add_option("--rig", a->rig, "rig file (sweepskin rig) overriding the detection on a scan");
    cmd->add_flag("--scan", a->scan, "treat a skinned glTF character as a scan (skin ignored)");
    cmd->add_option("--clips-from", a->clips_from,
                    "add the clips of this humanoid (.glb/.gltf), retargeted by limb "
                    "correspondence at 30 keys per second");
    cmd->add_option("--report", a->report, "write the fit report as JSON");
    auto* exact = cmd->add_flag("--exact", a->exact,
                                "keep per-vertex residuals: the rest pose is exact (default)");
    cmd->add_flag("--lattice-only", a->lattice_only, "no per-vertex residuals: the lattices alone")
        ->excludes(exact);
    cmd->add_option("--keys", a->options.keys_per_bone,
                    "key ellipsoids per bone (plus one at the elbow/knee)")
        ->check(CLI::Range(1, 32));
    cmd->add_option("--levels", a->options.levels,
                    "fit this many lattice levels (default: adaptive); MBA fits exactly N, least "
                    "squares at most N, each paying for itself")
        ->check(CLI::Range(0, 10));
    std::vector<std::string> fit_names;
    for (const baker::LatticeFit fit : kLatticeFits) fit_names.push_back(lattice_fit_name(fit));
    cmd->add_option("--lattice-fit", a->lattice_fit,
                    "how each lattice level is fitted: least_squares (penalized, no denser than "
                    "the data), mba (multilevel B-spline approximation), or automatic: least "
                    "squares for adaptive levels, MBA for --levels N")
        ->check(CLI::IsMember(fit_names))
        ->capture_default_str();
    cmd->add_option(
           "--tolerance", a->options.tolerance,
           "adaptive levels stop once every vertex is within this fraction of the limb length")
        ->capture_default_str()
        ->check(number_from(0.0, 1.0));
    cmd->add_option(
           "--surface-rows", a->options.surface_rows,
           "a point cloud's limbs are output as a surface grid of this many rows (0: none)")
        ->capture_default_str()
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--surface-columns", a->options.surface_columns,
                    "columns around each limb of that surface grid")
        ->capture_default_str()
        ->check(CLI::Range(3, 4096));
    cmd->add_flag("--strict", a->options.strict,
                  "fail if a limb cannot be modelled instead of skinning it");
    cmd->callback([a] { run_bake(*a); });
}

}  // namespace sweepskin::cli
