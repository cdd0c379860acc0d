// `sweepskin inspect`: a readable summary of a character file.
#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "character_file.h"
#include "commands.h"

namespace sweepskin::cli {
namespace {

const char* interpolation_name(Interpolation i) {
    switch (i) {
        case Interpolation::step:
            return "STEP";
        case Interpolation::linear:
            return "LINEAR";
        case Interpolation::cubic_spline:
            return "CUBICSPLINE";
    }
    return "?";
}

std::string node_label(const Scene& scene, int32_t node) {
    const std::string& name = scene.skeleton.names[node];
    return name.empty() ? "#" + std::to_string(scene.source_nodes[node]) : name;
}

void print_scene(const Scene& scene) {
    std::printf("  nodes: %zu\n", scene.skeleton.size());
    size_t vertices = 0, triangles = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& p : scene.meshes[inst.mesh].primitives)
            vertices += p.positions.size(), triangles += p.indices.size() / 3;
    std::printf("  mesh instances: %zu (%zu vertices, %zu triangles in all)\n",
                scene.instances.size(), vertices, triangles);
    for (const MeshInstance& inst : scene.instances) {
        const Mesh& mesh = scene.meshes[inst.mesh];
        std::printf("    node %-24s mesh %d '%s': %s", node_label(scene, inst.node).c_str(),
                    inst.mesh, mesh.name.c_str(),
                    inst.skin >= 0 ? ("skin " + std::to_string(inst.skin)).c_str() : "rigid");
        if (!mesh.default_weights.empty())
            std::printf(", %zu morph targets", mesh.default_weights.size());
        std::printf("\n");
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const Primitive& prim = mesh.primitives[p];
            std::printf("      primitive %zu: %zu vertices, %zu triangles, %u influences%s\n", p,
                        prim.positions.size(), prim.indices.size() / 3, prim.influences,
                        prim.uvs.empty() ? "" : ", uv");
        }
    }
    std::printf("  skins: %zu\n", scene.skins.size());
    for (size_t s = 0; s < scene.skins.size(); ++s) {
        const Skin& skin = scene.skins[s];
        std::printf("    skin %zu '%s': %zu joints (", s, skin.name.c_str(), skin.joints.size());
        for (size_t j = 0; j < skin.joints.size(); ++j)
            std::printf("%s%s", j ? ", " : "", node_label(scene, skin.joints[j]).c_str());
        std::printf(")\n");
    }
    if (const float apart = skin_bind_disagreement(scene); apart > 0.0f) {
        std::map<int32_t, size_t> placed;  // joints each skin places in the shared bind pose
        for (size_t n = 0; n < scene.skeleton.size(); ++n)
            if (const int32_t s = bind_skin(scene, int32_t(n)); s >= 0) ++placed[s];
        std::printf("    the skins' bind poses disagree by up to %.4g; the shared bind pose takes",
                    double(apart));
        for (const auto& [s, count] : placed)
            std::printf("%s %zu joints from skin %d", s == placed.begin()->first ? "" : ",", count,
                        s);
        std::printf(" (pose --bind shows every mesh at its own)\n");
    }
    std::printf("  clips: %zu\n", scene.clips.size());
    for (size_t c = 0; c < scene.clips.size(); ++c) {
        const Clip& clip = scene.clips[c];
        std::set<std::string> kinds;
        for (const Channel& ch : clip.channels) kinds.insert(interpolation_name(ch.interpolation));
        std::string interp;
        for (const std::string& k : kinds) interp += (interp.empty() ? "" : "/") + k;
        std::printf("    clip %zu '%s': %.3f s from %.3f s, %zu channels, %s\n", c,
                    clip.name.c_str(), double(clip.duration), double(clip.start),
                    clip.channels.size(), interp.empty() ? "no keys" : interp.c_str());
    }
}

void print_limbs(const SweepAsset& asset) {
    std::printf("  sweep limbs: %zu (character size %.4g)\n", asset.limbs.size(),
                double(asset.height));
    for (const Limb& l : asset.limbs) {
        std::printf(
            "    %-10s joints %s, %s, %s; bones %.4g + %.4g; %zu vertices; %zu key ellipsoids; "
            "hinge offset %.3g\n",
            l.name.c_str(), node_label(asset.scene, l.joints[0]).c_str(),
            node_label(asset.scene, l.joints[1]).c_str(),
            node_label(asset.scene, l.joints[2]).c_str(), double(l.rest_length[0]),
            double(l.rest_length[1]), l.vertices.size(), l.keys.size(), double(l.hinge_offset));
        if (asset.scene.skins.size() > 1)
            std::printf("      fitted in the bind pose of skin %d\n",
                        bind_skin(asset.scene, l.joints[0]));
        for (const DisplacementLayer& layer : l.layers) {
            std::printf("      layer (instance %u, primitive %u): %zu levels, finest %ux%u cells",
                        layer.instance, layer.primitive, layer.levels.size(), layer.lattice.columns,
                        layer.lattice.cells);
            std::printf(" (levels:");
            for (const Lattice& level : layer.levels)
                std::printf(" %ux%u", level.columns, level.cells);
            std::printf(")\n");
        }
    }
}

void run_inspect(const std::string& input) {
    const CharacterFile c = load_character(input);
    std::printf("%s%s\n", input.c_str(), c.baked ? " (baked: the sweep of its limbs)" : "");
    print_scene(c.asset.scene);
    if (c.baked) print_limbs(c.asset);
}

}  // namespace

void add_inspect_command(CLI::App& app) {
    auto input = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand(
        "inspect", "Summarize a character file (.glb, .gltf) or a baked .sweep asset");
    cmd->add_option("input", *input, "character file (.glb, .gltf) or .sweep asset")->required();
    cmd->callback([input] { run_inspect(*input); });
}

}  // namespace sweepskin::cli
