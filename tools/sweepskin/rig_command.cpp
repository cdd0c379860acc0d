// `sweepskin rig`: the feature points and joints detected on a scan (paper §4.1) as a rig file
// to correct by hand and give back to `sweepskin bake --rig`; the file and the terminal say which
// rule placed each and where rules disagree.
#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "numbers.h"
#include "scan_file.h"
#include "sweepskin/file_output.h"

namespace sweepskin::cli {
namespace {

struct RigArgs {
    std::string input, rig, output;
};

// "rule: name, name; rule: name" for (name, rule) pairs, rules in their first appearance's order.
std::string by_rule(const std::vector<std::pair<std::string, std::string>>& placed) {
    std::vector<std::pair<std::string, std::string>> groups;  // rule, names
    for (const auto& [name, rule] : placed) {
        auto g = std::find_if(groups.begin(), groups.end(),
                              [&, &rule = rule](const auto& x) { return x.first == rule; });
        if (g == groups.end())
            groups.push_back({rule, name});
        else
            g->second += ", " + name;
    }
    std::string out;
    for (const auto& [rule, names] : groups) out += (out.empty() ? "" : "; ") + rule + ": " + names;
    return out;
}

void run_rig(const RigArgs& args) {
    const ScanRig scan = load_scan_rig(args.input, args.rig);
    // A root joint's parent is null in the rig file.
    const std::string json = baker::rig_json(scan.rig);
    require_finite_text(json, args.output, "parent");
    std::string error;
    if (!write_file_atomically(args.output, json, &error)) throw CommandError(error);
    std::printf("wrote %s (%zu feature points, %zu joints; %zu %s)\n", args.output.c_str(),
                scan.rig.feature_points.size(), scan.rig.joints.size(),
                scan.geometry.positions.size(),
                scan.geometry.faces.empty() ? "points" : "vertices");
    std::vector<std::pair<std::string, std::string>> joints;
    for (const baker::RigJoint& j : scan.rig.joints) joints.push_back({j.name, j.rule});
    std::printf("feature points by rule: %s\njoints by rule: %s\n",
                by_rule(scan.rig.feature_rules).c_str(), by_rule(joints).c_str());
    for (const baker::RigDisagreement& d : scan.rig.disagreements)
        std::printf("disagreement on %s: kept %s; %s puts it %.1f %% of the height away (%s)\n",
                    d.name.c_str(), d.kept.c_str(), d.other.c_str(), 100.0 * d.apart,
                    d.why.c_str());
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
