// `sweepskin pose`: world-space positions and normals of every mesh primitive after posing.
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "character_file.h"
#include "commands.h"
#include "numbers.h"
#include "posed_character.h"
#include "sweepskin/file_output.h"
#include "sweepskin/gltf/save.h"
#include "sweepskin/gpu/context.h"
#include "sweepskin/scene.h"

namespace sweepskin::cli {
namespace {

struct PoseArgs {
    std::string input;
    PoseOptions pose;
    double time = 0.0;
    std::string out;
};

// `points`' coordinates as one flat JSON array; CommandError naming `output` and the element if
// one is not finite, which JSON has no number for.
void append_floats(std::string& out, const std::vector<glm::vec3>& points,
                   const std::string& output, const std::string& field) {
    char buf[32];
    out += '[';
    const float* values = points.empty() ? nullptr : &points[0].x;
    for (size_t i = 0; i < 3 * points.size(); ++i) {
        if (!std::isfinite(values[i]))
            throw CommandError(output + ": " + field + "[" + std::to_string(i) +
                               "] is not a finite number, so nothing is written.");
        const int n = std::snprintf(buf, sizeof buf, i ? ",%.9g" : "%.9g", double(values[i]));
        out.append(buf, size_t(n));
    }
    out += ']';
}

struct PosedPrimitive {
    size_t instance, primitive;
    std::vector<glm::vec3> positions, normals;
};

// Each primitive's slice of the character's deformed vertices (6 floats each).
std::vector<PosedPrimitive> split_primitives(const Scene& scene,
                                             const std::vector<float>& vertices) {
    std::vector<PosedPrimitive> out;
    size_t first = 0;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        for (size_t p = 0; p < scene.meshes[inst.mesh].primitives.size(); ++p) {
            const size_t n = scene.meshes[inst.mesh].primitives[p].positions.size();
            PosedPrimitive posed{i, p, std::vector<glm::vec3>(n), std::vector<glm::vec3>(n)};
            for (size_t v = 0; v < n; ++v) {
                const float* record = &vertices[6 * (first + v)];
                posed.positions[v] = glm::vec3(record[0], record[1], record[2]);
                posed.normals[v] = glm::vec3(record[3], record[4], record[5]);
            }
            out.push_back(std::move(posed));
            first += n;
        }
    }
    return out;
}

// The JSON of the foundation issue: node name and index, mesh, primitive, flat xyz arrays.
// `output` names where it goes, for the error.
std::string posed_json(const Scene& scene, const std::vector<PosedPrimitive>& posed,
                       const std::string& output) {
    std::string out = "{\"meshes\":[";
    for (size_t k = 0; k < posed.size(); ++k) {
        const MeshInstance& inst = scene.instances[posed[k].instance];
        out += k ? ",{" : "{";
        out += "\"node\":" + nlohmann::json(scene.skeleton.names[inst.node]).dump();
        out += ",\"node_index\":" + std::to_string(scene.source_nodes[inst.node]);
        out += ",\"mesh\":" + std::to_string(inst.mesh);
        out += ",\"primitive\":" + std::to_string(posed[k].primitive);
        const std::string field = "meshes[" + std::to_string(k) + "].";
        out += ",\"positions\":";
        append_floats(out, posed[k].positions, output, field + "positions");
        out += ",\"normals\":";
        append_floats(out, posed[k].normals, output, field + "normals");
        out += '}';
    }
    out += "]}\n";
    return out;
}

// The posed meshes as a .glb for any viewer (primitives without triangles are left out).
std::string posed_glb(const Scene& scene, const std::vector<PosedPrimitive>& posed) {
    std::vector<gltf::MeshView> views;
    for (const PosedPrimitive& p : posed) {
        const MeshInstance& inst = scene.instances[p.instance];
        const Primitive& prim = scene.meshes[inst.mesh].primitives[p.primitive];
        if (prim.indices.empty()) continue;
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

void run_pose(const PoseArgs& o) {
    const CharacterFile character = load_character(o.input);
    const Scene& scene = character.asset.scene;
    gpu::Context context;  // the GPU backend's; current for the rest of the command
    std::string error;
    if (o.pose.backend == "gpu" && !gpu::Context::create(&context, &error))
        throw CommandError("--backend gpu needs an OpenGL 4.3 context: " + error);
    PosedCharacter posed_character(character, o.input, o.pose);
    posed_character.pose_at(float(o.time));
    const std::vector<PosedPrimitive> posed = split_primitives(scene, posed_character.vertices());
    const bool glb = o.out.size() > 4 && o.out.compare(o.out.size() - 4, 4, ".glb") == 0;
    const bool to_stdout = o.out.empty() || o.out == "-";
    const std::string json =
        glb ? posed_glb(scene, posed)
            : posed_json(scene, posed, to_stdout ? "the JSON on standard output" : o.out);
    if (to_stdout) {
        std::fwrite(json.data(), 1, json.size(), stdout);
    } else if (!write_file_atomically(o.out, json, &error)) {
        throw CommandError(error);
    }
}

}  // namespace

void add_pose_command(CLI::App& app) {
    auto o = std::make_shared<PoseArgs>();
    CLI::App* cmd = app.add_subcommand(
        "pose",
        "Write world-space positions and normals of every mesh primitive after posing, as JSON");
    cmd->add_option("input", o->input, "character file (.glb, .gltf) or baked .sweep asset")
        ->required();
    add_pose_options(cmd, o->pose);
    cmd->add_option("--time", o->time,
                    "time in seconds on the clip's timeline; clamped to its keys")
        ->check(number_from(-kMaxFloat, kMaxFloat));
    cmd->add_option("--out,-o", o->out,
                    "output file: JSON, or a .glb of the posed meshes (default: JSON on stdout)");
    cmd->callback([o] { run_pose(*o); });
}

}  // namespace sweepskin::cli
