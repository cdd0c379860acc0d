// The bake pipeline (docs/design.md §2): bind mesh -> limbs from the skeleton -> rest
// cross-sections -> segmentation -> key ellipsoids and their splines -> displacements -> MBA
// lattices -> asset.
#include "sweepskin/baker/bake.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "bind_mesh.h"
#include "cross_section.h"
#include "displacement.h"
#include "ellipsoid_fit.h"
#include "mba.h"
#include "reconstruction.h"
#include "segment.h"
#include "skeleton.h"
#include "sweepskin/character.h"
#include "twist_profile.h"

namespace sweepskin::baker {
namespace {

constexpr uint32_t kMaxLevels = 10;
constexpr size_t kControlsPerMbaVertex = 64;
// A least-squares level pays for itself when it cuts a layer's largest error by a fifth.
constexpr double kLeastLevelGain = 0.2;

class StageClock {
  public:
    StageClock(BakeReport* report, const BakeOptions& options)
        : report_(report), options_(options) {}
    void lap(const char* stage) {
        if (options_.progress) options_.progress(stage);
        const auto now = std::chrono::steady_clock::now();
        const double s = std::chrono::duration<double>(now - last_).count();
        last_ = now;
        for (auto& [name, total] : report_->stage_seconds)
            if (name == stage) {
                total += s;
                return;
            }
        report_->stage_seconds.push_back({stage, s});
    }

  private:
    BakeReport* report_;
    const BakeOptions& options_;
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

ErrorStats error_stats(const std::vector<double>& errors) {
    ErrorStats e;
    for (double x : errors) e.rms += x * x, e.max = std::max(e.max, x);
    if (!errors.empty()) e.rms = std::sqrt(e.rms / double(errors.size()));
    return e;
}

// Bakes one limb into `limb`; returns an empty string or the reason it cannot be modelled.
// How many cross-sections (rings of the source mesh) hold vertices at these arc lengths: each
// vertex lies on its own plane, and planes closer than 1e-4 of the limb count as one.
size_t cross_sections(std::vector<float> s, float length) {
    std::sort(s.begin(), s.end());
    size_t count = 0;
    for (size_t i = 0; i < s.size(); ++i)
        if (i == 0 || s[i] - s[i - 1] > 1e-4f * length) ++count;
    return count;
}

std::string bake_limb(const BindMesh& mesh, const Skeleton& skeleton, const LimbChain& chain,
                      const BodyFrame& body, const BakeOptions& options, Limb* limb,
                      LimbReport* report, StageClock& clock) {
    const LimbInfluence influence = limb_influence(skeleton, mesh, chain);
    RestSections rest = make_rest_sections(chain, mesh, body, influence.limb);
    const float length = rest.limb.rest_length[0] + rest.limb.rest_length[1];
    report->length = length;
    report->hinge_offset = rest.limb.hinge_offset;
    for (int i = 0; i < 2; ++i)
        if (!(rest.limb.rest_length[i] > 1e-4f * mesh.height))
            return std::string(i == 0 ? "the upper" : "the lower") + " bone has zero length";
    clock.lap("cross_section");

    LimbSegment segment = segment_limb(mesh, rest, influence);
    report->rigid_vertices = drop_rigid_pieces(mesh, segment);
    report->vertices = segment.vertices.size();
    report->behind_hinge = segment.behind_hinge;
    report->s_begin = segment.s_begin, report->s_end = segment.s_end;
    report->cross_sections = cross_sections(segment.s, length);
    clock.lap("segment");
    if (segment.vertices.empty() && report->rigid_vertices > 0)
        return "every piece of it is rigid, riding one bone (skinning moves it exactly)";
    // The sweep needs each bone to span two rings of the mesh (two cross-sections): one ring
    // is a disc, not a limb.
    for (int bone = 0; bone < 2; ++bone) {
        std::vector<float> on_bone;  // a ring on the joint belongs to both bones
        const float joint = rest.limb.rest_length[0], near = 1e-4f * length;
        for (const float s : segment.s)
            if (bone == 0 ? s < joint + near : s > joint - near) on_bone.push_back(s);
        const size_t rings = cross_sections(on_bone, length);
        if (rings < 2)
            return std::string("its ") + (bone == 0 ? "upper" : "lower") + " bone spans " +
                   (rings == 1 ? "only one ring" : "no ring") + " of the mesh (two are needed)";
    }
    if (std::string why = fit_key_ellipsoids(mesh, segment, options.keys_per_bone, rest);
        !why.empty())
        return why;
    report->keys = rest.limb.keys.size();
    clock.lap("ellipsoid_fit");

    const Displacements disp = sample_displacements(mesh, rest, segment);
    rest.limb.s_begin = segment.s_begin;
    rest.limb.s_end = segment.s_end;
    clock.lap("displacement");

    float perimeter = 0.0f;
    for (const KeyEllipsoid& k : rest.limb.keys)
        perimeter += 6.2831853f * std::sqrt(0.5f * (k.semi_x * k.semi_x + k.semi_y * k.semi_y));
    perimeter /= float(rest.limb.keys.size());
    std::vector<double> lattice_err;
    // One layer per connected piece of surface (segment vertices are in ascending order, so
    // pieces come in the order of their first vertex: deterministic).
    std::vector<uint32_t> pieces;
    for (uint32_t v : segment.vertices)
        if (std::find(pieces.begin(), pieces.end(), mesh.piece[v]) == pieces.end())
            pieces.push_back(mesh.piece[v]);
    for (uint32_t piece : pieces) {
        std::vector<size_t> members;  // indices into the segment
        for (size_t i = 0; i < segment.vertices.size(); ++i)
            if (mesh.piece[segment.vertices[i]] == piece) members.push_back(i);
        const uint32_t layer_index = uint32_t(rest.limb.layers.size());
        DisplacementLayer layer;
        layer.instance = mesh.surfaces[mesh.surface[piece]].first;
        layer.primitive = mesh.surfaces[mesh.surface[piece]].second;
        std::vector<float> s_values;
        for (size_t i : members) s_values.push_back(segment.s[i]);
        layer.s_begin = *std::min_element(s_values.begin(), s_values.end());
        layer.s_end = std::max(*std::max_element(s_values.begin(), s_values.end()),
                               layer.s_begin + 1e-6f * length);
        layer.v_table = make_v_table(s_values, layer.s_begin, layer.s_end);

        // Lattice hierarchy (paper §4.5): 4 columns around at the coarsest level and square-ish
        // cells, doubling until the worst vertex is within the tolerance. The finest lattice
        // is sized to the vertices it fits (the sampling interval), so noise is not fitted and
        // the map stays compact: least squares stops at the first level with as many control
        // values as vertices (and starts no denser), MBA's averaging, which leaves most control
        // values of a level to a few vertices each, at 64 per vertex.
        const uint32_t columns0 = 4;
        const float span = layer.s_end - layer.s_begin;
        uint32_t cells0 = std::max(1u, uint32_t(std::lround(span / (perimeter / float(columns0)))));
        MbaLimits limits;
        limits.fit = options.lattice_fit;
        limits.max_levels = options.levels ? options.levels : kMaxLevels;
        limits.tolerance = options.levels ? 0.0f : options.tolerance * length;
        if (options.lattice_fit == LatticeFit::least_squares) {
            limits.data_density = members.size();
            limits.least_gain = kLeastLevelGain;
            // Level 0 no denser than the data either, down to one cell.
            cells0 = std::clamp(uint32_t(members.size() / columns0), 4u, cells0 + 3) - 3;
        } else if (!options.levels) {
            limits.max_controls = std::max<size_t>(kControlsPerMbaVertex * members.size(), 64);
        }
        LatticeSamples samples;
        for (size_t i : members) {
            samples.u.push_back(disp.u[i]);
            samples.v.push_back(layer.v_of(segment.s[i]));
            samples.value.push_back(disp.d[i]);
        }
        MbaResult fit = fit_multilevel(samples, columns0, cells0, limits);
        layer.lattice = std::move(fit.collapsed);
        layer.levels = std::move(fit.levels);
        LayerReport layer_report{layer.instance, layer.primitive, uint32_t(members.size()), {}};
        for (const Lattice& level : layer.levels)
            layer_report.levels.push_back({level.columns, level.cells});
        report->layers.push_back(std::move(layer_report));

        // Bind, then measure the lattice's fit at the vertices in their rest planes (the
        // errors as drawn are measured on the whole asset: measure_as_drawn).
        for (size_t k = 0; k < members.size(); ++k) {
            const size_t i = members[k];
            const float s = segment.s[i], u = disp.u[i], v = samples.v[k];
            const float lattice_d = evaluate(layer.lattice, u, v);
            const float residual = options.residuals ? disp.d[i] - lattice_d : 0.0f;
            rest.limb.vertices.push_back({segment.vertices[i], layer_index, s, v, u, residual});
            const SectionFrame f = section_at(rest.limb, rest.pose, s);
            const glm::vec3& p = mesh.positions[segment.vertices[i]];
            lattice_err.push_back(glm::distance(sweep_point(rest.limb, f, s, u, lattice_d), p));
        }
        rest.limb.layers.push_back(std::move(layer));
    }
    std::sort(rest.limb.vertices.begin(), rest.limb.vertices.end(),
              [](const LimbVertex& a, const LimbVertex& b) { return a.vertex < b.vertex; });
    report->lattice_fit = error_stats(lattice_err);
    clock.lap("mba");
    TwistProfile twist = fit_twist_profile(rest.limb, mesh, skeleton);
    rest.limb.twist_profile = std::move(twist.shares);
    rest.limb.twist_reach = twist.reach;
    report->largest_edge_twist = twist.largest_edge_share;
    clock.lap("twist_profile");
    *limb = std::move(rest.limb);
    return {};
}

nlohmann::ordered_json stats_json(const ErrorStats& e, float length) {
    return {{"rms", e.rms},
            {"max", e.max},
            {"rms_relative", e.rms / length},
            {"max_relative", e.max / length}};
}

// The skin placing `node` at the bind pose, by name (or index where it has none).
std::string skin_label(const Scene& scene, int32_t node) {
    const int32_t skin = bind_skin(scene, node);
    if (skin < 0) return "none";
    const std::string& name = scene.skins[size_t(skin)].name;
    return name.empty() ? "#" + std::to_string(skin) : "'" + name + "'";
}

nlohmann::ordered_json limb_json(const LimbReport& l) {
    nlohmann::ordered_json j = {
        {"name", l.name}, {"joints", l.joints}, {"reason", l.reason}, {"modelled", l.modelled}};
    if (!l.modelled) j["problem"] = l.problem;
    j["vertices"] = l.vertices;
    j["vertices_behind_hinge"] = l.behind_hinge;
    j["rigid_vertices"] = l.rigid_vertices;
    j["length"] = l.length;
    j["arc_length_range"] = {l.s_begin, l.s_end};
    j["hinge_offset"] = l.hinge_offset;
    j["cross_sections"] = l.cross_sections;
    j["key_ellipsoids"] = l.keys;
    j["largest_edge_twist"] = l.largest_edge_twist;
    if (!l.fitted_in_skin.empty()) j["fitted_in_skin"] = l.fitted_in_skin;
    nlohmann::ordered_json layers = nlohmann::ordered_json::array();
    for (const LayerReport& layer : l.layers) {
        nlohmann::ordered_json levels = nlohmann::ordered_json::array();
        for (const auto& [columns, cells] : layer.levels)
            levels.push_back({{"columns", columns}, {"cells", cells}});
        layers.push_back({{"instance", layer.instance},
                          {"primitive", layer.primitive},
                          {"vertices", layer.vertices},
                          {"levels", levels}});
    }
    j["layers"] = layers;
    j["error_lattice_fit"] = stats_json(l.lattice_fit, l.length);
    j["error_lattice_only"] = stats_json(l.lattice_only, l.length);
    j["error_with_residuals"] = stats_json(l.with_residuals, l.length);
    return j;
}

std::string metadata_json(const BakeReport& report, const BakeOptions& options) {
    nlohmann::ordered_json j;
    j["generator"] = "sweepskin bake";
    j["source"] = std::filesystem::path(report.source).filename().string();
    j["options"] = {{"keys_per_bone", options.keys_per_bone},
                    {"lattice_fit", lattice_fit_name(options.lattice_fit)},
                    {"levels", options.levels},
                    {"tolerance", options.tolerance},
                    {"residuals", options.residuals}};
    j["height"] = report.height;
    nlohmann::ordered_json limbs = nlohmann::ordered_json::array();
    for (const LimbReport& l : report.limbs) limbs.push_back(limb_json(l));
    j["limbs"] = limbs;
    return j.dump();
}

// Every vertex of the asset at the bind pose, in its vertex order: the skinning, or with `rig`
// the sweep.
std::vector<glm::vec3> bind_pose_positions(const SweepAsset& asset,
                                           const std::shared_ptr<SweepRig>& rig) {
    Character character;
    std::string error;
    make_character(asset, rig, rig ? Deformer::sweep : Deformer::lbs, &character, &error);
    set_bind_pose(asset.scene, character.pose);
    const SweepStatePtr frame = make_sweep_state(asset);
    update_character(character, frame.get());
    std::vector<glm::vec3> out(vertex_count(asset.scene));
    const std::vector<OutputPrimitive> layout =
        interleaved_layout(asset.scene, sizeof(glm::vec3), 0, kNoAttribute);
    deform_character(character, frame.get(), layout, out.data(), out.size() * sizeof(glm::vec3));
    return out;
}

// Each modelled limb's rest-pose error as the runtime draws the asset at the bind pose (its
// lattices through OpenSubdiv, the seam band at the torso cut blended into the skinning), with
// the lattices alone and with the residuals, against the skinned source.
bool measure_as_drawn(const SweepAsset& asset, BakeReport* report, std::string* error) {
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, error);
    if (!rig) {
        *error = asset.scene.source + ": " + *error;
        return false;
    }
    const std::vector<glm::vec3> source = bind_pose_positions(asset, nullptr);
    const auto errors = [&](const std::vector<glm::vec3>& drawn, const Limb& limb) {
        std::vector<double> e;
        for (const LimbVertex& v : limb.vertices)
            e.push_back(glm::distance(drawn[v.vertex], source[v.vertex]));
        return error_stats(e);
    };
    const std::vector<glm::vec3> exact = bind_pose_positions(asset, rig);
    for (size_t l = 0; l < asset.limbs.size(); ++l)
        if (!set_detail(asset, *rig, l, {}, 0.0f, error)) return false;
    const std::vector<glm::vec3> lattice_only = bind_pose_positions(asset, rig);
    for (LimbReport& lr : report->limbs)
        for (const Limb& limb : asset.limbs)
            if (limb.name == lr.name) {
                lr.lattice_only = errors(lattice_only, limb);
                lr.with_residuals = errors(exact, limb);
            }
    return true;
}

}  // namespace

const char* lattice_fit_name(LatticeFit fit) {
    const char* names[] = {"automatic", "least_squares", "mba"};  // in LatticeFit's order
    return names[size_t(fit)];
}

bool bake(const Scene& scene, const BakeOptions& given, SweepAsset* asset, BakeReport* report,
          std::string* error) {
    BakeOptions options = given;
    if (options.lattice_fit == LatticeFit::automatic)
        options.lattice_fit = options.levels ? LatticeFit::mba : LatticeFit::least_squares;
    *report = BakeReport();
    report->source = scene.source;
    report->lattice_fit = options.lattice_fit;
    StageClock clock(report, options);
    const BindMesh mesh = make_bind_mesh(scene);
    report->height = mesh.height;
    report->vertices = mesh.positions.size();
    std::vector<char> is_joint(scene.skeleton.size(), 0);
    for (size_t v = 0; v < mesh.nodes.size(); ++v)
        for (int k = 0; k < kMaxInfluences; ++k)
            if (mesh.nodes[v][k] >= 0 && mesh.weights[v][k] > 0.0f) is_joint[mesh.nodes[v][k]] = 1;
    // Joints of a skin count even when no vertex uses them: chains continue through them.
    for (const Skin& skin : scene.skins)
        for (int32_t j : skin.joints) is_joint[j] = 1;
    clock.lap("bind_mesh");

    const LimbSearch search = find_limbs(scene.skeleton, mesh, is_joint);
    for (const std::string& note : search.notes) report->warnings.push_back(note);
    clock.lap("skeleton");
    if (search.limbs.empty()) {
        *error = scene.source + ": no limbs found (" +
                 (scene.skins.empty() ? "the file has no skin and " : "") +
                 "no joints are named or shaped like arms and legs).";
        return false;
    }

    SweepAsset out;
    out.scene = scene;
    out.height = mesh.height;
    report->skin_disagreement = skin_bind_disagreement(scene);
    for (const LimbChain& chain : search.limbs) {
        LimbReport lr;
        lr.name = limb_name(chain.kind, chain.side);
        for (int32_t j : chain.joints)
            lr.joints.push_back(scene.skeleton.names[j].empty()
                                    ? "#" + std::to_string(scene.source_nodes[j])
                                    : scene.skeleton.names[j]);
        lr.reason = chain.reason;
        if (report->skin_disagreement > 0.0f)
            lr.fitted_in_skin = skin_label(scene, chain.joints[0]);
        Limb limb;
        lr.problem =
            bake_limb(mesh, scene.skeleton, chain, search.body, options, &limb, &lr, clock);
        lr.modelled = lr.problem.empty();
        if (lr.modelled) {
            report->limb_vertices += limb.vertices.size();
            out.limbs.push_back(std::move(limb));
        } else {
            const std::string message =
                scene.source + ": " + lr.name + " cannot be modelled (" + lr.problem + ")";
            if (options.strict) {
                *error = message + ".";
                return false;
            }
            report->warnings.push_back(message + "; it falls back to linear blend skinning.");
        }
        report->limbs.push_back(std::move(lr));
    }
    if (out.limbs.empty() && options.strict) {
        *error = scene.source + ": no limb could be modelled.";
        return false;
    }
    add_reconstruction(out, options.surface_rows, options.surface_columns);
    clock.lap("reconstruction");
    if (!measure_as_drawn(out, report, error)) return false;
    clock.lap("as_drawn");
    out.metadata = metadata_json(*report, options);
    *asset = std::move(out);
    return true;
}

std::string report_json(const BakeReport& report) {
    nlohmann::ordered_json j;
    j["source"] = report.source;
    j["height"] = report.height;
    j["vertices"] = report.vertices;
    j["limb_vertices"] = report.limb_vertices;
    j["skin_disagreement"] = report.skin_disagreement;
    j["lattice_fit"] = lattice_fit_name(report.lattice_fit);
    nlohmann::ordered_json limbs = nlohmann::ordered_json::array();
    for (const LimbReport& l : report.limbs) limbs.push_back(limb_json(l));
    j["limbs"] = limbs;
    nlohmann::ordered_json stages = nlohmann::ordered_json::object();
    double total = 0;
    for (const auto& [name, s] : report.stage_seconds) stages[name] = s, total += s;
    stages["total"] = total;
    j["stage_seconds"] = stages;
    nlohmann::ordered_json sections = nlohmann::ordered_json::object();
    for (const auto& [tag, bytes] : report.section_bytes) sections[tag] = bytes;
    j["section_bytes"] = sections;
    j["peak_memory_bytes"] = report.peak_memory_bytes;
    j["warnings"] = report.warnings;
    return j.dump(2) + "\n";
}

std::string report_table(const BakeReport& report) {
    std::string out;
    char line[256];
    if (report.skin_disagreement > 0.0f) {
        std::snprintf(line, sizeof line,
                      "The skins disagree on the bind pose by up to %.3g %% of the height; each "
                      "limb is fitted in one skin's (below) and each mesh bound at its own.\n",
                      100.0 * report.skin_disagreement / report.height);
        out += line;
    }
    std::snprintf(line, sizeof line, "%-10s %-36s %7s %4s %-18s %22s %22s %11s\n", "limb", "joints",
                  "verts", "keys", "lattice (finest)", "lattice-only rms/max %",
                  "with residuals max", "edge twist");
    out += line;
    for (const LimbReport& l : report.limbs) {
        std::string joints;
        for (const std::string& j : l.joints) joints += (joints.empty() ? "" : ",") + j;
        if (joints.size() > 36) joints = joints.substr(0, 33) + "...";
        if (!l.modelled) {
            std::snprintf(line, sizeof line, "%-10s %-36s  skinned (%s)\n", l.name.c_str(),
                          joints.c_str(), l.problem.c_str());
            out += line;
            continue;
        }
        char lattice[32];
        size_t controls = 0;
        for (const LayerReport& layer : l.layers)
            controls += size_t(layer.levels.back().first) * (layer.levels.back().second + 3);
        std::snprintf(lattice, sizeof lattice, "%zu layers, %zu ctl", l.layers.size(), controls);
        std::snprintf(line, sizeof line,
                      "%-10s %-36s %7zu %4zu %-18s %10.3f / %9.3f %22.2e %11.2f%s%s\n",
                      l.name.c_str(), joints.c_str(), l.vertices, l.keys, lattice,
                      100.0 * l.lattice_only.rms / l.length, 100.0 * l.lattice_only.max / l.length,
                      l.with_residuals.max, l.largest_edge_twist,
                      l.fitted_in_skin.empty() ? "" : "  fitted in ", l.fitted_in_skin.c_str());
        out += line;
    }
    return out;
}

}  // namespace sweepskin::baker
