// `sweepskin pose`: world-space positions and normals of every mesh primitive after posing.
#include <cmath>
#include <cstdio>
#include <functional>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "character_file.h"
#include "commands.h"
#include "output_file.h"
#include "rotate_option.h"
#include "sweepskin/gltf/save.h"
#include "sweepskin/scene.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::cli {
namespace {

struct PoseOptions {
    std::string input;
    std::string clip;
    double time = 0.0;
    bool bind = false;
    std::string mode = "lbs";
    std::vector<std::string> rotations, bends, twists;
    std::string pose_file;
    std::vector<std::string> scales;
    bool keep_volume = false;
    std::string out;
};

// One primitive's world-space positions and normals under the chosen deformer.
using Deform =
    std::function<bool(size_t instance, size_t primitive, Span<glm::vec3> scratch_p,
                       Span<glm::vec3> scratch_n, VertexOutput positions, VertexOutput normals)>;

// LIMB=F: the uniform scale control of a sweep limb's moving ellipse.
void apply_scale(const SweepAsset& asset, const std::string& spec, SweepState& state) {
    const size_t eq = spec.rfind('=');
    float factor;
    char tail;
    if (eq == std::string::npos ||
        std::sscanf(spec.c_str() + eq + 1, "%f%c", &factor, &tail) != 1 || !(factor > 0.0f) ||
        !std::isfinite(factor))
        throw CommandError("--scale '" + spec +
                           "' is not of the form LIMB=FACTOR with a positive factor.");
    const std::string name = spec.substr(0, eq);
    for (size_t l = 0; l < asset.limbs.size(); ++l)
        if (asset.limbs[l].name == name) {
            state.controls[l].scale = factor;
            return;
        }
    std::string names;
    for (const Limb& l : asset.limbs) names += (names.empty() ? "" : ", ") + l.name;
    throw CommandError(asset.scene.source + ": has no sweep limb '" + name + "' (limbs: " + names +
                       ").");
}

void append_floats(std::string& out, const float* values, size_t count) {
    char buf[32];
    out += '[';
    for (size_t i = 0; i < count; ++i) {
        const int n = std::snprintf(buf, sizeof buf, i ? ",%.9g" : "%.9g", double(values[i]));
        out.append(buf, size_t(n));
    }
    out += ']';
}

struct PosedPrimitive {
    size_t instance, primitive;
    std::vector<glm::vec3> positions, normals;
};

std::vector<PosedPrimitive> pose_primitives(const Scene& scene, const Deform& deform) {
    std::vector<PosedPrimitive> out;
    std::vector<glm::vec3> scratch_p, scratch_n;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        for (size_t p = 0; p < scene.meshes[inst.mesh].primitives.size(); ++p) {
            const size_t n = scene.meshes[inst.mesh].primitives[p].positions.size();
            PosedPrimitive posed{i, p, std::vector<glm::vec3>(n), std::vector<glm::vec3>(n)};
            scratch_p.resize(n), scratch_n.resize(n);
            if (!deform(i, p, scratch_p, scratch_n, {&posed.positions[0].x}, {&posed.normals[0].x}))
                throw CommandError(scene.source + ": mesh " + std::to_string(inst.mesh) +
                                   " cannot be deformed (inconsistent skin data).");
            out.push_back(std::move(posed));
        }
    }
    return out;
}

// The JSON of the foundation issue: node name and index, mesh, primitive, flat xyz arrays.
std::string posed_json(const Scene& scene, const std::vector<PosedPrimitive>& posed) {
    std::string out = "{\"meshes\":[";
    for (size_t k = 0; k < posed.size(); ++k) {
        const MeshInstance& inst = scene.instances[posed[k].instance];
        out += k ? ",{" : "{";
        out += "\"node\":" + nlohmann::json(scene.skeleton.names[inst.node]).dump();
        out += ",\"node_index\":" + std::to_string(scene.source_nodes[inst.node]);
        out += ",\"mesh\":" + std::to_string(inst.mesh);
        out += ",\"primitive\":" + std::to_string(posed[k].primitive);
        out += ",\"positions\":";
        append_floats(out, &posed[k].positions[0].x, 3 * posed[k].positions.size());
        out += ",\"normals\":";
        append_floats(out, &posed[k].normals[0].x, 3 * posed[k].normals.size());
        out += '}';
    }
    out += "]}\n";
    return out;
}

// The posed meshes as a .glb for any viewer (primitives without triangles as points).
std::string posed_glb(const Scene& scene, const std::vector<PosedPrimitive>& posed) {
    std::vector<gltf::MeshView> views;
    for (const PosedPrimitive& p : posed) {
        const MeshInstance& inst = scene.instances[p.instance];
        const Primitive& prim = scene.meshes[inst.mesh].primitives[p.primitive];
        const std::string& node = scene.skeleton.names[inst.node];
        views.push_back(
            {(node.empty() ? "node" + std::to_string(scene.source_nodes[inst.node]) : node) + "_" +
                 std::to_string(p.primitive),
             p.positions, p.normals, prim.uvs, prim.indices});
    }
    std::vector<uint8_t> bytes;
    std::string error;
    if (!gltf::save_glb(views, "sweepskin pose", &bytes, &error))
        throw CommandError(scene.source + ": " + error);
    return std::string(bytes.begin(), bytes.end());
}

void run_pose(const PoseOptions& o) {
    const Character character = load_character(o.input);
    const SweepAsset& asset = character.asset;
    const Scene& scene = asset.scene;
    const bool sweep = o.mode == "sweep";
    if (sweep && !character.baked)
        throw CommandError(
            o.input + ": --mode sweep needs a baked .sweep asset (run `sweepskin bake` first).");
    if (!sweep && (!o.scales.empty() || o.keep_volume))
        throw CommandError(
            "--scale and --volume control the sweep deformer: use them with --mode sweep.");

    ScenePose pose = make_pose(scene);
    pose.dual_quaternions = o.mode == "dqs";
    if (o.bind) set_bind_pose(scene, pose);
    if (!o.clip.empty()) {
        const int32_t clip = scene.find_clip(o.clip);
        if (clip < 0)
            throw CommandError(o.input + ": has no clip named or numbered '" + o.clip + "' (" +
                               std::to_string(scene.clips.size()) +
                               " clips; see `sweepskin inspect`).");
        if (!std::isfinite(o.time))
            throw CommandError("--time must be a finite number of seconds.");
        sample(scene.clips[clip], float(o.time), pose.locals, pose.weights);
    }
    if (!o.pose_file.empty()) apply_pose_file(scene, o.pose_file, pose);
    for (const std::string& r : o.rotations) apply_rotation(scene, r, pose);
    for (const std::string& b : o.bends) apply_limb_motion(asset, b, LimbMotion::bend, pose);
    for (const std::string& t : o.twists) apply_limb_motion(asset, t, LimbMotion::twist, pose);
    update_matrices(scene, pose);

    std::vector<PosedPrimitive> posed;
    if (sweep) {
        const SweepRig rig = make_sweep_rig(asset);
        SweepState state = make_sweep_state(asset);
        state.keep_volume = o.keep_volume;
        for (const std::string& spec : o.scales) apply_scale(asset, spec, state);
        update_sweep(asset, rig, pose, state);
        posed = pose_primitives(scene, [&](size_t i, size_t p, Span<glm::vec3>, Span<glm::vec3>,
                                           VertexOutput op, VertexOutput on) {
            return deform_primitive_sweep(asset, rig, pose, state, i, p, op, on);
        });
    } else {
        const Skinning skinning = o.mode == "dqs" ? Skinning::dual_quaternion : Skinning::linear;
        posed = pose_primitives(scene, [&](size_t i, size_t p, Span<glm::vec3> sp,
                                           Span<glm::vec3> sn, VertexOutput op, VertexOutput on) {
            return deform_primitive(scene, pose, i, p, sp, sn, op, on, skinning);
        });
    }
    const bool glb = o.out.size() > 4 && o.out.compare(o.out.size() - 4, 4, ".glb") == 0;
    const std::string json = glb ? posed_glb(scene, posed) : posed_json(scene, posed);
    std::string error;
    if (o.out.empty() || o.out == "-") {
        std::fwrite(json.data(), 1, json.size(), stdout);
    } else if (!write_file_atomically(o.out, json, &error)) {
        throw CommandError(error);
    }
}

}  // namespace

void add_pose_command(CLI::App& app) {
    auto o = std::make_shared<PoseOptions>();
    CLI::App* cmd = app.add_subcommand(
        "pose",
        "Write world-space positions and normals of every mesh primitive after posing, as JSON");
    cmd->add_option("input", o->input, "character file (.glb, .gltf) or baked .sweep asset")
        ->required();
    cmd->add_option("--clip", o->clip,
                    "clip name or index (default: no clip, the stored node pose)");
    cmd->add_option("--time", o->time,
                    "time in seconds on the clip's timeline; clamped to its keys");
    cmd->add_flag("--bind", o->bind, "start from the bind pose given by the inverse bind matrices");
    cmd->add_option(
           "--mode", o->mode,
           "deformer: lbs (linear blend skinning, default), dqs (dual quaternion skinning) or "
           "sweep (ellipsoidal sweep limbs; needs a .sweep asset)")
        ->check(CLI::IsMember({"lbs", "dqs", "sweep"}));
    cmd->add_option("--scale", o->scales,
                    "LIMB=FACTOR: scale a sweep limb's moving ellipse (e.g. arm_left=1.2)")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_flag("--volume", o->keep_volume,
                  "sweep: bulge bent elbows and knees so each limb keeps its volume");
    cmd->add_option(
           "--rotate", o->rotations,
           "JOINT=x,y,z,DEG: rotate a joint about an axis of its local frame, after the clip")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--pose-file", o->pose_file,
                    "JSON {\"rotations\": [{\"joint\", \"axis\", \"degrees\"}...]}: many "
                    "--rotate at once, after the clip and before any --rotate");
    cmd->add_option("--bend", o->bends,
                    "LIMB=DEG: bend a limb's elbow (forward) or knee (backward), after --rotate")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--twist", o->twists,
                    "LIMB=DEG: turn a limb's wrist or ankle about the forearm or shin")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--out,-o", o->out,
                    "output file: JSON, or a .glb of the posed meshes (default: JSON on stdout)");
    cmd->callback([o] { run_pose(*o); });
}

}  // namespace sweepskin::cli
