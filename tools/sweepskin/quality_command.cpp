// `sweepskin quality`: how well each deformer keeps every limb's shape under a pose, measured on
// the limb's own triangles against the bind pose: enclosed volume, the smallest cross-section,
// self-intersections and the largest jump of the normal across an edge.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "character_file.h"
#include "commands.h"
#include "numbers.h"
#include "quality.h"
#include "rotate_option.h"
#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegrees = 57.295779513082321;
// Cross-section planes per limb, evenly spaced strictly inside the limb (section_s); then the
// middle joint's bisector plane and the end joint's plane.
constexpr int kSections = 64, kJointPlane = kSections, kEndPlane = kSections + 1,
              kPlanes = kSections + 2;
// A section counts when its segments close up to this fraction of its perimeter, so planes that
// leave the limb through a slanted cut (near the armpit or crotch) do not.
constexpr double kClosedGap = 1e-4;
// Edges near the middle joint: both ends within this many hinge offsets of it.
constexpr float kJointRegion = 1.5f;
// The lower bone's sections are cut from every triangle near it, not only the limb's own: a vertex
// counts when it is nearer this bone than any other limb bone, at most this many times the limb's
// largest distance from the bone, and along it from the middle joint to this far past the end
// joint (in bone lengths), so that the plane at the end joint cuts a closed ring.
constexpr float kLowerReach = 1.5f, kPastEnd = 0.3f;

struct QualityOptions {
    std::string input;
    std::vector<std::string> rotations, bends, flexes, twists;
    int volume = 0;  // --volume 1, --no-volume -1: the sweep keeps volume unless -1
    bool json = false;
};

// The deformers compared, in the order they are reported.
constexpr Deformer kDeformers[] = {Deformer::sweep, Deformer::lbs, Deformer::dqs};

// Every vertex of the character in the asset's flat order (instance by instance, primitive by
// primitive), and every triangle in those indices.
struct Layout {
    size_t vertices = 0;
    std::vector<quality::Triangle> triangles;
};

Layout flat_layout(const Scene& scene) {
    Layout out;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives) {
            const uint32_t first = uint32_t(out.vertices);
            for (size_t k = 0; k + 2 < prim.indices.size(); k += 3)
                out.triangles.push_back({first + prim.indices[k], first + prim.indices[k + 1],
                                         first + prim.indices[k + 2]});
            out.vertices += prim.positions.size();
        }
    return out;
}

struct Mesh3 {
    std::vector<glm::vec3> positions, normals;
};

// Every vertex of the character as updated for its deformer (planar_layout: all positions, then
// all normals).
Mesh3 deform_all(const Character& character, const SweepState* frame,
                 const std::vector<OutputPrimitive>& layout, size_t vertices) {
    std::vector<glm::vec3> both(2 * vertices);
    if (!deform_character(character, frame, layout, both.data(), both.size() * sizeof(glm::vec3)))
        throw CommandError(character.asset->scene.source +
                           ": cannot be deformed (inconsistent skin data).");
    return {std::vector<glm::vec3>(both.begin(), both.begin() + ptrdiff_t(vertices)),
            std::vector<glm::vec3>(both.begin() + ptrdiff_t(vertices), both.end())};
}

// One limb's share of the mesh, fixed by the bind pose.
struct LimbGeometry {
    std::vector<quality::Triangle> triangles;            // all three vertices on the limb, welded
    std::vector<quality::Triangle> lower_triangles;      // all three near the lower bone, welded
    std::vector<quality::Edge> joint_edges, seam_edges;  // unwelded, as the normals are
};

// Distance from p to the segment from a to b, and p's position along it (0 at a, 1 at b).
std::pair<float, float> from_segment(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 d = b - a;
    const float t = glm::dot(p - a, d) / std::max(glm::dot(d, d), 1e-12f);
    return {glm::distance(p, a + std::clamp(t, 0.0f, 1.0f) * d), t};
}

// Whether each vertex (at `rest`) is near limb l's lower bone (kLowerReach, kPastEnd): whatever
// moves it there, the section through it belongs to the forearm or shin.
std::vector<bool> near_lower_bone(const SweepAsset& asset, size_t l, const Mesh3& rest,
                                  Span<const LimbPose> rest_limbs) {
    const Limb& limb = asset.limbs[l];
    const LimbPose& pose = rest_limbs[l];
    const glm::vec3 end = pose.joint[1] + (1.0f + kPastEnd) * (pose.joint[2] - pose.joint[1]);
    float radius = 0.0f;
    for (const LimbVertex& v : limb.vertices)
        if (v.s > limb.rest_length[0])
            radius = std::max(
                radius, from_segment(rest.positions[v.vertex], pose.joint[1], pose.joint[2]).first);
    std::vector<bool> near(rest.positions.size(), false);
    for (size_t i = 0; i < near.size(); ++i) {
        const glm::vec3& p = rest.positions[i];
        const auto [distance, along] = from_segment(p, pose.joint[1], end);
        if (along < 0.0f || along > 1.0f || distance > kLowerReach * radius) continue;
        bool nearest = true;
        for (size_t o = 0; o < rest_limbs.size && nearest; ++o)
            for (int bone = 0; bone < 2 && nearest; ++bone)
                if (o != l || bone == 0)
                    nearest =
                        from_segment(p, rest_limbs[o].joint[bone], rest_limbs[o].joint[bone + 1])
                            .first >= distance;
        near[i] = nearest;
    }
    return near;
}

LimbGeometry limb_geometry(const SweepAsset& asset, size_t l, const Layout& layout,
                           const std::vector<uint32_t>& weld, const Mesh3& rest,
                           Span<const LimbPose> rest_limbs) {
    const Limb& limb = asset.limbs[l];
    std::vector<float> s(layout.vertices, std::nanf(""));
    for (const LimbVertex& v : limb.vertices) s[v.vertex] = v.s;
    const auto on_limb = [&](uint32_t v) { return !std::isnan(s[v]); };
    std::vector<bool> lower = near_lower_bone(asset, l, rest, rest_limbs);
    for (const LimbVertex& v : limb.vertices)
        if (v.s > limb.rest_length[0]) lower[v.vertex] = true;
    LimbGeometry g;
    for (const quality::Triangle& t : layout.triangles) {
        const quality::Triangle welded = {weld[t[0]], weld[t[1]], weld[t[2]]};
        if (lower[t[0]] && lower[t[1]] && lower[t[2]]) g.lower_triangles.push_back(welded);
        if (on_limb(t[0]) && on_limb(t[1]) && on_limb(t[2])) g.triangles.push_back(welded);
    }
    const float joint = limb.rest_length[0], reach = kJointRegion * limb.hinge_offset;
    for (const quality::Edge& e : quality::unique_edges(layout.triangles)) {
        const bool a = on_limb(e[0]), b = on_limb(e[1]);
        if (a != b) {
            g.seam_edges.push_back(e);
        } else if (a && std::abs(s[e[0]] - joint) < reach && std::abs(s[e[1]] - joint) < reach) {
            g.joint_edges.push_back(e);
        }
    }
    return g;
}

// The planes' rest arc lengths: from the limb's cut at the torso to its end or the end joint,
// whichever is further.
float section_s(const Limb& limb, int k) {
    const float far = std::max(limb.s_end, limb.rest_length[0] + limb.rest_length[1]);
    return limb.s_begin + (far - limb.s_begin) * (float(k) + 0.5f) / float(kSections);
}

// The cutting planes of a limb under a pose: kSections planes perpendicular to the posed bones
// at the rest arc lengths section_s(k), the bisector plane of the middle joint, and the plane
// through the end joint perpendicular to the lower bone. These
// rather than the sweep's own planes (section_at), because the sweep's bend fan spreads over
// much of the limb at acute bends, and its tilted planes would cut a skinned arm obliquely. A
// bone's plane is bounded by the bisector so that a plane reaching into the other bone's half
// of the limb (near a bent joint, or where an acute bend folds the other bone back across it)
// can be recognized and left out: there the section of one bone is not defined.
std::array<quality::SlicePlane, kPlanes> section_planes(const Limb& limb, const LimbPose& pose) {
    const glm::vec3 sum = pose.dir[0] + pose.dir[1];
    const glm::vec3 bisector = glm::length(sum) > 1e-6f ? glm::normalize(sum) : pose.dir[0];
    std::array<quality::SlicePlane, kPlanes> planes;
    for (int k = 0; k < kSections; ++k) {
        const float s = section_s(limb, k);
        const bool upper = s <= limb.rest_length[0];
        quality::SlicePlane& p = planes[k];
        p.origin = upper ? pose.joint[0] + s / limb.rest_length[0] * pose.length[0] * pose.dir[0]
                         : pose.joint[1] + (s - limb.rest_length[0]) / limb.rest_length[1] *
                                               pose.length[1] * pose.dir[1];
        p.normal = pose.dir[upper ? 0 : 1];
        p.keep_from = pose.joint[1];
        p.keep_direction = upper ? -bisector : bisector;
    }
    planes[kJointPlane].origin = pose.joint[1];
    planes[kJointPlane].normal = bisector;
    planes[kEndPlane] = {pose.joint[2], pose.dir[1], pose.joint[1], bisector};
    return planes;
}

// The base surface's grid (tessellate_posed_base): fine enough along the limb that the bend fan
// gets a dozen rows at 150 degrees.
constexpr uint32_t kBaseRows = 128, kBaseColumns = 32;

// Self-intersecting triangle pairs of limb l's base surface as `state` poses it.
size_t base_self_intersections(const SweepAsset& asset, const SweepRig& rig,
                               const SweepState& state, size_t l) {
    TriangleMesh base;
    tessellate_posed_base(asset, rig, state, l, kBaseRows, kBaseColumns, base);
    std::vector<Triangle> triangles;
    for (size_t k = 0; k + 2 < base.indices.size(); k += 3)
        triangles.push_back({base.indices[k], base.indices[k + 1], base.indices[k + 2]});
    // The grid's column at u = 1 repeats u = 0: welded, neighbours across it share indices.
    return quality::count_self_intersections(
        base.positions,
        quality::remap_triangles(triangles, quality::weld_positions(base.positions)));
}

// Whether a section measures the whole limb at its plane: closed, and all on its bone's side.
bool usable(const quality::Section& s) {
    return s.segments > 0 && s.outside == 0 && s.gap <= kClosedGap * s.perimeter && s.area > 0;
}

// Measures of one limb in one frame.
struct Measures {
    double volume = kNaN;
    size_t self_intersections = 0;
    double joint_jump = 0, seam_jump = 0;            // radians
    std::array<quality::Section, kPlanes> sections;  // at section_planes(limb, pose)
};

Measures measure(const Limb& limb, const LimbGeometry& g, const LimbPose& limb_pose,
                 const Mesh3& mesh, const std::vector<uint32_t>& weld) {
    Measures m;
    // Welded positions: a split vertex takes its representative's position, as the triangles do.
    std::vector<glm::vec3> welded(mesh.positions.size());
    for (size_t v = 0; v < welded.size(); ++v) welded[v] = mesh.positions[weld[v]];
    m.volume = quality::enclosed_volume(welded, g.triangles, limb_pose.joint[1]);
    m.self_intersections = quality::count_self_intersections(welded, g.triangles);
    m.joint_jump = quality::largest_normal_angle(mesh.normals, g.joint_edges);
    m.seam_jump = quality::largest_normal_angle(mesh.normals, g.seam_edges);
    const std::array<quality::SlicePlane, kPlanes> planes = section_planes(limb, limb_pose);
    for (int k = 0; k < kPlanes; ++k) {
        const bool lower =
            k == kEndPlane || (k < kSections && section_s(limb, k) > limb.rest_length[0]);
        m.sections[k] =
            quality::cross_section(welded, lower ? g.lower_triangles : g.triangles, planes[k]);
    }
    return m;
}

// Posed / rest cross-section areas over the planes where both sections are usable: the smallest,
// and the one at the middle joint (its bisector plane). Empty where no plane is: a limb mesh that
// is not a closed tube, or an acute bend, where the bisector plane runs along both bones.
struct SectionRatios {
    std::optional<double> smallest;
    std::optional<double> at;  // the smallest's rest s, as a fraction of the limb's length
    size_t planes = 0;         // planes compared
    std::optional<double> joint;
};

SectionRatios section_ratios(const Limb& limb, const Measures& posed, const Measures& rest) {
    SectionRatios out;
    const float length = limb.rest_length[0] + limb.rest_length[1];
    for (int k = 0; k < kPlanes; ++k) {
        const quality::Section &r = rest.sections[k], &p = posed.sections[k];
        if (!usable(r) || !usable(p)) continue;
        const double ratio = p.area / r.area;
        ++out.planes;
        if (k == kJointPlane) out.joint = ratio;
        const float s = k == kJointPlane ? limb.rest_length[0]
                        : k == kEndPlane ? length
                                         : section_s(limb, k);
        if (!out.smallest || ratio < *out.smallest) out.smallest = ratio, out.at = s / length;
    }
    return out;
}

// A measure, or null where there is none.
nlohmann::ordered_json optional_json(const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json();
}

// A posed limb's measures against its rest ones (`rest` null: the rest limb itself).
nlohmann::ordered_json measures_json(const Limb& limb, const Measures& m, const Measures* rest) {
    nlohmann::ordered_json j;
    if (rest) {
        const SectionRatios sections = section_ratios(limb, m, *rest);
        j["volume_ratio"] = m.volume / rest->volume;
        j["min_section_ratio"] = optional_json(sections.smallest);
        j["min_section_at"] = optional_json(sections.at);
        j["joint_section_ratio"] = optional_json(sections.joint);
        j["sections_compared"] = sections.planes;
    } else {
        j["volume"] = m.volume;
    }
    j["self_intersections"] = m.self_intersections;
    j["normal_jump_joint_deg"] = m.joint_jump * kDegrees;
    j["normal_jump_seam_deg"] = m.seam_jump * kDegrees;
    return j;
}

// `v` with `precision` decimals, or n/a where there is none, `width` wide.
std::string cell(const std::optional<double>& v, int width, int precision) {
    char text[32];
    if (v)
        std::snprintf(text, sizeof text, "%*.*f", width, precision, *v);
    else
        std::snprintf(text, sizeof text, "%*s", width, "n/a");
    return text;
}

// One row of the table.
std::string table_row(const Limb& limb, const char* mode, const Measures& m, const Measures* rest) {
    char row[256];
    if (rest) {
        const SectionRatios sections = section_ratios(limb, m, *rest);
        std::snprintf(row, sizeof row, "%-11s %-6s %8.3f %s %s %s", limb.name.c_str(), mode,
                      m.volume / rest->volume, cell(sections.smallest, 9, 3).c_str(),
                      cell(sections.at, 7, 2).c_str(), cell(sections.joint, 9, 3).c_str());
    } else {
        std::snprintf(row, sizeof row, "%-11s %-6s %8s %9s %7s %9s", limb.name.c_str(), mode, "1",
                      "1", "-", "1");
    }
    std::string out = row;
    std::snprintf(row, sizeof row, " %9zu %10.1f %10.1f\n", m.self_intersections,
                  m.joint_jump * kDegrees, m.seam_jump * kDegrees);
    return out + row;
}

void run_quality(const QualityOptions& o) {
    const CharacterFile file = load_character(o.input);
    if (!file.baked)
        throw CommandError(o.input + ": is not a baked .sweep asset (see `sweepskin bake`).");
    const SweepAsset& asset = file.asset;
    if (asset.limbs.empty()) throw CommandError(o.input + ": has no sweep limbs to measure.");
    const Scene& scene = asset.scene;
    std::string error;
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    if (!rig) throw CommandError(o.input + ": cannot draw its sweep: " + error + ".");
    const Layout layout = flat_layout(scene);
    const std::vector<OutputPrimitive> planar = planar_layout(scene);
    Character character;
    make_character(asset, rig, Deformer::sweep, &character, &error);

    // The limbs at the bind pose; the rest shape is the source mesh, which skinning reproduces
    // there.
    set_bind_pose(scene, character.pose);
    const SweepStatePtr bind_frame = make_sweep_state(asset);
    update_character(character, bind_frame.get());
    set_deformer(character, Deformer::lbs);
    update_character(character, nullptr);
    const Mesh3 rest_mesh = deform_all(character, nullptr, planar, layout.vertices);
    const std::vector<uint32_t> weld = quality::weld_positions(rest_mesh.positions);
    const Span<const LimbPose> bind_limbs = posed_limbs(*bind_frame);

    ScenePose& pose = character.pose;
    set_bind_pose(scene, pose);
    for (const std::string& r : o.rotations) apply_rotation(scene, r, pose);
    for (const std::string& b : o.bends) apply_limb_motion(asset, b, LimbMotion::bend, pose);
    for (const std::string& f : o.flexes) apply_limb_motion(asset, f, LimbMotion::flex, pose);
    for (const std::string& t : o.twists) apply_limb_motion(asset, t, LimbMotion::twist, pose);
    character.shape.keep_volume = o.volume >= 0;
    const SweepStatePtr frame = make_sweep_state(asset);
    std::vector<Mesh3> posed;
    for (const Deformer d : kDeformers) {
        set_deformer(character, d);
        update_character(character, frame.get());
        posed.push_back(deform_all(character, frame.get(), planar, layout.vertices));
    }
    const SweepState& state = *frame;
    const Span<const LimbPose> limbs = posed_limbs(state);

    nlohmann::ordered_json json = {{"input", o.input},
                                   {"rotations", o.rotations},
                                   {"bends", o.bends},
                                   {"flexes", o.flexes},
                                   {"twists", o.twists},
                                   {"keep_volume", character.shape.keep_volume},
                                   {"sections_per_limb", kSections},
                                   {"limbs", nlohmann::ordered_json::array()}};
    // The table shows numbers of the JSON, so both are written only once all are checked.
    char line[256];
    std::snprintf(line, sizeof line, "%-11s %-6s %8s %9s %7s %9s %9s %10s %10s\n", "limb", "mode",
                  "volume", "min sect", "at s", "joint sct", "self-isct", "joint deg", "seam deg");
    std::string table = line;
    for (size_t l = 0; l < asset.limbs.size(); ++l) {
        const Limb& limb = asset.limbs[l];
        const LimbGeometry g = limb_geometry(asset, l, layout, weld, rest_mesh, bind_limbs);
        const Measures rest = measure(limb, g, bind_limbs[l], rest_mesh, weld);
        nlohmann::ordered_json limb_json = {{"name", limb.name},
                                            {"triangles", g.triangles.size()},
                                            {"joint_edges", g.joint_edges.size()},
                                            {"seam_edges", g.seam_edges.size()},
                                            {"rest", measures_json(limb, rest, nullptr)},
                                            {"modes", nlohmann::ordered_json::object()}};
        table += table_row(limb, "rest", rest, nullptr);
        for (size_t d = 0; d < posed.size(); ++d) {
            const Measures m = measure(limb, g, limbs[l], posed[d], weld);
            limb_json["modes"][deformer_name(kDeformers[d])] = measures_json(limb, m, &rest);
            table += table_row(limb, deformer_name(kDeformers[d]), m, &rest);
        }
        const size_t base = base_self_intersections(asset, *rig, state, l);
        limb_json["base_surface"] = {
            {"rows", kBaseRows}, {"columns", kBaseColumns}, {"self_intersections", base}};
        // The angle between the bones, which --bend changes from the bind pose's.
        const auto between = [](const LimbPose& p) {
            return std::acos(std::clamp(glm::dot(p.dir[0], p.dir[1]), -1.0f, 1.0f)) * kDegrees;
        };
        const double bent = between(limbs[l]), bent_at_rest = between(bind_limbs[l]);
        limb_json["bend_deg"] = {{"rest", bent_at_rest}, {"posed", bent}};
        std::snprintf(line, sizeof line, "%-11s %-6s %8s %9s %7s %9s %9zu %10s %10s\n",
                      limb.name.c_str(), "base", "-", "-", "-", "-", base, "-", "-");
        table += line;
        std::snprintf(line, sizeof line,
                      "%-11s %-6s %.1f degrees between the bones (%.1f at rest)\n",
                      limb.name.c_str(), "bent", bent, bent_at_rest);
        table += line;
        json["limbs"].push_back(std::move(limb_json));
    }
    require_finite(json, o.json ? "the quality JSON" : "the quality table");
    std::printf("%s", o.json ? (json.dump(2) + "\n").c_str() : table.c_str());
}

}  // namespace

void add_quality_command(CLI::App& app) {
    auto o = std::make_shared<QualityOptions>();
    CLI::App* cmd = app.add_subcommand(
        "quality",
        "Measure each limb's volume, cross-sections, self-intersections and normal jumps "
        "under a pose, for every deformer, against the bind pose");
    cmd->add_option("input", o->input, "baked character (.sweep)")->required();
    cmd->add_option(
           "--rotate", o->rotations,
           "JOINT=x,y,z,DEG: rotate a joint about an axis of its local frame, from the bind pose")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--bend", o->bends,
                    "LIMB=DEG: bend a limb's elbow (forward) or knee (backward), after --rotate")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--flex", o->flexes,
                    "LIMB=DEG: bend a limb's elbow or knee as --bend does until DEG lie between "
                    "its bones, after --bend")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--twist", o->twists,
                    "LIMB=DEG: turn a limb's wrist or ankle about the forearm or shin")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_flag("--volume,!--no-volume", o->volume,
                  "the sweep deformer keeps each limb's volume (the default), or not");
    cmd->add_flag("--json", o->json,
                  "write the measures as JSON on standard output instead of a table");
    cmd->callback([o] { run_quality(*o); });
}

}  // namespace sweepskin::cli
