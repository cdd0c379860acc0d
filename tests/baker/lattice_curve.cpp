// The lattice trial (scripts/lattice_curve.sh): for each character given, baked lattice-only with
// each fit at 1..6 levels and adaptively (the default), the bytes its lattice levels take per
// limb vertex against its worst limb's rest-pose error as the runtime draws it, as a Markdown
// table on stdout.
#include <cstdio>
#include <string>

#include "sweepskin/baker/bake.h"
#include "sweepskin/baker/scan.h"
#include "sweepskin/gltf/load.h"

namespace {

using namespace sweepskin;

struct Bytes {
    double levels = 0;  // the levels as stored (format 6: 16-bit codes, a 16-byte header each)
    double float_levels = 0;  // as format 5 stored them: floats, and the collapsed lattice too
    double section = 0;       // the whole LATT section as stored
};

Bytes lattice_bytes(const SweepAsset& asset) {
    Bytes b;
    for (const Limb& limb : asset.limbs)
        for (const DisplacementLayer& layer : limb.layers) {
            for (const Lattice& level : layer.levels) {
                b.levels += 16 + 2 * double(level.control.size());
                b.float_levels += 12 + 4 * double(level.control.size());
            }
            b.float_levels += 12 + 4 * double(layer.lattice.control.size());
        }
    for (const auto& [tag, size] : asset_section_sizes(serialize_asset(asset)))
        if (tag == "LATT") b.section = double(size);
    return b;
}

double stage_seconds(const baker::BakeReport& report, const char* stage) {
    double total = 0;
    for (const auto& [name, s] : report.stage_seconds)
        if (!stage || name == stage) total += s;
    return total;
}

// A skinned glTF as it is; anything else (a point cloud, a mesh scan) through the rig the scan
// path detects, as `sweepskin bake` does.
bool load_character(const std::string& path, Scene* scene, std::string* error) {
    const std::string extension = path.substr(path.find_last_of('.') + 1);
    if (extension == "glb" || extension == "gltf") return gltf::load(path, scene, error);
    baker::ScanGeometry scan;
    baker::Rig rig;
    std::vector<std::string> notes;
    return baker::load_scan(path, &scan, error) &&
           baker::detect_rig(scan, {}, &rig, &notes, error) &&
           baker::make_scan_scene(scan, rig, scene, error);
}

// One row per fit and level count for `scene`; false with `error` if it does not bake.
bool print_curve(const Scene& scene, std::string* error) {
    const std::string name = scene.source.substr(scene.source.find_last_of('/') + 1);
    for (const baker::LatticeFit fit : {baker::LatticeFit::mba, baker::LatticeFit::least_squares})
        for (uint32_t levels = 1; levels <= 7; ++levels) {
            baker::BakeOptions options;
            options.residuals = false;
            options.lattice_fit = fit;
            options.levels = levels == 7 ? 0 : levels;  // 0: adaptive, the default
            SweepAsset asset;
            baker::BakeReport report;
            if (!baker::bake(scene, options, &asset, &report, error)) return false;
            if (report.limb_vertices == 0) {  // nothing swept: no curve
                std::printf("| %s | (no limb swept) | | 0 | | | | | | 0 of %zu | | |\n",
                            name.c_str(), report.limbs.size());
                return true;
            }
            double rms = 0, max = 0;
            size_t modelled = 0, at_bar = 0;
            for (const baker::LimbReport& l : report.limbs) {
                if (!l.modelled) continue;
                const double r = l.lattice_only.rms / l.length, m = l.lattice_only.max / l.length;
                rms = std::max(rms, r), max = std::max(max, m);
                ++modelled, at_bar += r <= 0.002 && m <= 0.01;
            }
            const Bytes b = lattice_bytes(asset);
            const double n = double(report.limb_vertices);
            std::printf(
                "| %s | %s | %s | %zu | %.2f | %.1f | %.2f | %.3f | %.3f | %zu of %zu | %.3f | "
                "%.3f |\n",
                name.c_str(), baker::lattice_fit_name(fit),
                options.levels ? std::to_string(levels).c_str() : "adaptive", report.limb_vertices,
                b.levels / n, b.float_levels / n, b.section / n, 100 * rms, 100 * max, at_bar,
                modelled, stage_seconds(report, "mba"), stage_seconds(report, nullptr));
        }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    std::printf(
        "| character | fit | levels | limb vertices | level bytes / limb vertex (16-bit) | as "
        "floats, "
        "with the collapsed lattice (format 3-5, before deflate) | LATT section / limb vertex (as "
        "stored) | worst limb RMS %% | worst limb max "
        "%% | limbs at the bar | fit s | bake s |\n| --- | --- | --- | --- | --- | --- | --- | "
        "--- | --- | --- | --- | --- |\n");
    for (int a = 1; a < argc; ++a) {
        Scene scene;
        std::string error;
        if (!load_character(argv[a], &scene, &error) || !print_curve(scene, &error)) {
            std::fprintf(stderr, "%s\n", error.c_str());
            return 1;
        }
    }
    return 0;
}
