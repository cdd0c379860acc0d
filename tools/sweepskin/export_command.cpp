// `sweepskin export`: the sweep model of a `.sweep` asset at bind as a glTF binary, so the
// reconstruction can be inspected in any glTF viewer.
#include <algorithm>
#include <cstdio>
#include <utility>

#include "commands.h"
#include "sweepskin/asset.h"
#include "sweepskin/file_output.h"
#include "sweepskin/gltf/save.h"
#include "sweepskin/tessellate.h"

namespace sweepskin::cli {
namespace {

struct ExportArgs {
    std::string input, output, what = "base";
    uint32_t rows = 128, columns = 64;
};

struct NamedMesh {
    std::string name;
    TriangleMesh mesh;
};

std::vector<NamedMesh> build_meshes(const SweepAsset& asset, const ExportArgs& args) {
    ScenePose pose = make_pose(asset.scene);
    set_bind_pose(asset.scene, pose);
    std::vector<NamedMesh> out;
    for (const Limb& limb : asset.limbs) {
        glm::mat4 bind[3];
        for (int i = 0; i < 3; ++i) bind[i] = pose.models[limb.joints[i]];
        const LimbPose rest = pose_limb(limb, bind, bind);
        if (args.what == "displaced") {
            for (size_t i = 0; i < limb.layers.size(); ++i) {
                out.push_back({limb.name + "_layer" + std::to_string(i), {}});
                tessellate_surface(limb, rest, &limb.layers[i], args.rows, args.columns,
                                   out.back().mesh);
            }
            continue;
        }
        out.push_back({limb.name, {}});
        TriangleMesh& mesh = out.back().mesh;
        if (args.what == "base") {
            tessellate_surface(limb, rest, nullptr, args.rows, args.columns, mesh);
        } else if (args.what == "ellipsoids") {
            for (const KeyEllipsoid& key : limb.keys)
                tessellate_ellipsoid(limb, rest, key, std::max(2u, args.columns / 2), args.columns,
                                     mesh);
        } else {
            for (int k = 0; k < 2; ++k) tessellate_bone(rest.joint[k], rest.joint[k + 1], mesh);
        }
    }
    if (args.what == "skeleton") {
        // The bones not drawn with a limb above.
        out.push_back({"skeleton", {}});
        tessellate_skeleton(asset.scene, pose.models, asset.limbs, out.back().mesh);
    }
    // A limb without key ellipsoids or a skin of one joint leaves nothing to draw.
    std::vector<NamedMesh> drawn;
    for (NamedMesh& m : out)
        if (!m.mesh.indices.empty()) drawn.push_back(std::move(m));
    return drawn;
}

void run_export(const ExportArgs& args) {
    SweepAsset asset;
    std::string error;
    if (!load_asset(args.input, &asset, &error)) throw CommandError(error);
    if (asset.limbs.empty() && args.what != "skeleton")
        throw CommandError(args.input + ": has no sweep limbs, so there is no " + args.what +
                           " to export.");
    const std::vector<NamedMesh> meshes = build_meshes(asset, args);
    std::vector<gltf::MeshView> views;
    size_t vertices = 0, triangles = 0;
    for (const NamedMesh& m : meshes) {
        views.push_back({m.name, m.mesh.positions, m.mesh.normals, m.mesh.uvs, m.mesh.indices});
        vertices += m.mesh.positions.size();
        triangles += m.mesh.indices.size() / 3;
    }
    std::vector<uint8_t> bytes;
    if (!gltf::save_glb(views, "sweepskin export", &bytes, &error))
        throw CommandError(args.output + ": cannot export " + args.input + ": " + error);
    if (!write_file_atomically(args.output, std::string(bytes.begin(), bytes.end()), &error))
        throw CommandError(error);
    std::printf("wrote %s (%zu bytes, %zu meshes, %zu vertices, %zu triangles)\n",
                args.output.c_str(), bytes.size(), meshes.size(), vertices, triangles);
}

}  // namespace

void add_export_command(CLI::App& app) {
    auto a = std::make_shared<ExportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "export", "Write the sweep model of a .sweep asset at bind as a glTF binary for viewers");
    cmd->add_option("input", a->input, ".sweep asset")->required();
    cmd->add_option("--what", a->what,
                    "base: the ellipse sweeps; displaced: one surface per displacement layer; "
                    "ellipsoids: the key ellipsoids; skeleton: the bones")
        ->capture_default_str()
        ->check(CLI::IsMember({"base", "displaced", "ellipsoids", "skeleton"}));
    cmd->add_option("-o,--out", a->output, "output .glb file")->required();
    cmd->add_option("--rows", a->rows, "grid rows along each limb")
        ->capture_default_str()
        ->check(CLI::Range(2, 4096));
    cmd->add_option("--columns", a->columns,
                    "grid columns around each limb and ellipsoid (half as many latitude bands)")
        ->capture_default_str()
        ->check(CLI::Range(3, 4096));
    cmd->callback([a] { run_export(*a); });
}

}  // namespace sweepskin::cli
