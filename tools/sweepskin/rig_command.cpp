// `sweepskin rig`: the feature points and joints detected on a scan (paper §4.1) as a rig file
// to correct by hand and give back to `sweepskin bake --rig`.
#include <cstdio>

#include "commands.h"
#include "output_file.h"
#include "scan_file.h"

namespace sweepskin::cli {
namespace {

struct RigArgs {
    std::string input, rig, output;
};

void run_rig(const RigArgs& args) {
    const ScanRig scan = load_scan_rig(args.input, args.rig);
    std::string error;
    if (!write_file_atomically(args.output, baker::rig_json(scan.rig), &error))
        throw CommandError(error);
    std::printf("wrote %s (%zu feature points, %zu joints; %zu %s)\n", args.output.c_str(),
                scan.rig.feature_points.size(), scan.rig.joints.size(),
                scan.geometry.positions.size(),
                scan.geometry.faces.empty() ? "points" : "vertices");
}

}  // namespace

void add_rig_command(CLI::App& app) {
    auto a = std::make_shared<RigArgs>();
    CLI::App* cmd = app.add_subcommand(
        "rig", "Detect the feature points and limb joints of a scan and write them as a rig file");
    cmd->add_option("input", a->input,
                    "scan (.obj, .ply, .off, or .glb/.gltf with any skin ignored)")
        ->required();
    cmd->add_option("--rig", a->rig, "rig file whose points and joints override the detection");
    cmd->add_option("-o,--out", a->output, "output rig .json")->required();
    cmd->callback([a] { run_rig(*a); });
}

}  // namespace sweepskin::cli
