// The offline baker: a skinned character (sweepskin::Scene) to a `.sweep` asset, following
// Hyun, Yoon, Kim, Jüttler, "Modeling and Deformation of Arms and Legs Based on Ellipsoidal
// Sweeping" §3-4.5. One file per stage in baker/src: skeleton (limbs), cross_section, segment,
// ellipsoid_fit, displacement, mba (with lattice_fit).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"
#include "sweepskin/scene.h"

namespace sweepskin::baker {

// How each level of a displacement lattice is fitted to the vertices: penalized least squares
// on lattices no denser than the data (baker/src/lattice_fit.cpp), or MBA's local averaging
// (Lee, Wolberg, Shin 1997; baker/src/mba.cpp) on lattices up to 64 control values per vertex.
// Least squares meets the accuracy target in a tenth of MBA's bytes or less (README, "Lattices
// sized to the data"), but stops at the data's density; MBA gives any number of levels asked for
// (deep hierarchies for multi-resolution editing). `automatic` takes least squares for adaptive
// levels and MBA for a level count.
enum class LatticeFit { automatic, least_squares, mba };
// "automatic", "least_squares", "mba"
SWEEPSKIN_BAKER_API const char* lattice_fit_name(LatticeFit fit);

struct BakeOptions {
    uint32_t keys_per_bone = 4;  // key ellipsoids per bone; one more sits on the elbow or knee
    // Lattice levels: 0 adds levels until every vertex is within tolerance * limb length or
    // the lattice is as dense as the data (64 control values per vertex with MBA); N > 0 fits
    // N levels (MBA exactly; least squares at most, still no denser than the data and each
    // level paying for itself: cutting the layer's largest error by a fifth).
    uint32_t levels = 0;
    float tolerance = 0.004f;
    LatticeFit lattice_fit = LatticeFit::automatic;
    bool residuals = true;  // keep per-vertex residuals so the rest pose is exact
    bool strict = false;    // fail when a limb cannot be modelled instead of skinning it
    // A point cloud's limbs get their reconstruction (base sweep + lattice) as a triangle grid of
    // rows along x columns around each limb (0 rows: none).
    uint32_t surface_rows = 96, surface_columns = 48;
    std::function<void(const char* stage)> progress;  // optional: called as each stage starts
};

struct ErrorStats {
    double rms = 0, max = 0;  // absolute, in the character's units
};

struct LayerReport {
    uint32_t instance, primitive;  // the source surface
    uint32_t vertices;
    std::vector<std::pair<uint32_t, uint32_t>>
        levels;  // columns x cells of each level, coarse first
};

struct LimbReport {
    std::string name;
    std::vector<std::string> joints;  // root, middle, end joint names
    std::string reason;               // how the joints were chosen
    size_t vertices = 0, behind_hinge = 0;
    size_t rigid_vertices = 0;  // on rigid pieces riding one bone, left to skinning
    float length = 0, s_begin = 0, s_end = 0, hinge_offset = 0;
    size_t cross_sections = 0;  // distinct planes holding the limb's vertices
    size_t keys = 0;
    // The largest share of the lower bone's twist that one mesh edge turns across under the
    // fitted twist profile: a twist of T cuts the faces there to about cos^2(share T / 2).
    double largest_edge_twist = 0;
    std::vector<LayerReport> layers;  // one displacement lattice per source surface
    // The rest-pose error: of the lattices' fit at the vertices, in their rest planes; and as the
    // runtime draws the asset at the bind pose (the seam band at the torso cut blended into the
    // skinning), with the lattices alone and with the residuals too (exact assets).
    ErrorStats lattice_fit, lattice_only, with_residuals;
    // The skin whose bind pose the limb was fitted in (bind_skin of its root joint), where the
    // character's skins disagree on the bind pose; empty otherwise.
    std::string fitted_in_skin;
    bool modelled = false;  // false: the limb falls back to linear blend skinning
    std::string problem;    // why it was not modelled
};

struct BakeReport {
    std::string source;
    float height = 0;
    size_t vertices = 0, limb_vertices = 0;
    LatticeFit lattice_fit = LatticeFit::least_squares;  // the fit used (never automatic)
    std::vector<LimbReport> limbs;
    // How far the skins' bind poses are apart (skin_bind_disagreement), in the character's units.
    float skin_disagreement = 0;
    std::vector<std::pair<std::string, double>> stage_seconds;
    std::vector<std::pair<std::string, size_t>> section_bytes;
    // The baking process's peak resident memory (loading, rig, bake, serializing), filled in by
    // whoever runs the bake as a process (the tool); 0: not measured.
    size_t peak_memory_bytes = 0;
    std::vector<std::string> warnings;
};

// Bakes every limb it can find. Returns false with one sentence in `error` when nothing can be
// baked (no limbs) or, with options.strict, when any limb cannot be modelled.
SWEEPSKIN_BAKER_API bool bake(const Scene& scene, const BakeOptions& options, SweepAsset* asset,
                              BakeReport* report, std::string* error);

// The report as JSON (stable key order), and as a short table for a terminal.
SWEEPSKIN_BAKER_API std::string report_json(const BakeReport& report);
SWEEPSKIN_BAKER_API std::string report_table(const BakeReport& report);

}  // namespace sweepskin::baker
