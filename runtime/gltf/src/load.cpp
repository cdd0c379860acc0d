// glTF 2.0 scenes: node hierarchy (§3.5), meshes and morph targets (§3.7), skins (§3.8).
#include "sweepskin/gltf/load.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <nlohmann/json.hpp>

#include "accessor.h"
#include "animation.h"
#include "compression.h"
#include "glb.h"
#include "sweep_extension_reader.h"

namespace sweepskin::gltf {
namespace {

// Images are never decoded: sweepskin needs geometry, skins and clips only.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
    return true;
}

void check_required_extensions(const std::vector<std::string>& required) {
    const auto& supported = supported_required_extensions();
    for (const std::string& ext : required)
        if (std::find(supported.begin(), supported.end(), ext) == supported.end())
            throw LoadError("requires the glTF extension " + ext +
                            ", which sweepskin does not support");
}

bool nearly_equal(const glm::mat4& a, const glm::mat4& b) {
    float largest = 1.0f, difference = 0.0f;
    for (int i = 0; i < 16; ++i) {
        largest = std::max(largest, std::abs(glm::value_ptr(b)[i]));
        difference = std::max(difference, std::abs(glm::value_ptr(a)[i] - glm::value_ptr(b)[i]));
    }
    return difference <= 1e-4f * largest;
}

Transform node_transform(const tinygltf::Node& node, std::vector<std::string>* warnings) {
    Transform t;
    if (node.matrix.size() == 16) {
        glm::mat4 m;
        for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(node.matrix[i]);
        // decompose() drops shear and fails on projections and zero scales: warn whenever the
        // TRS it found does not rebuild the matrix.
        if ((!decompose(m, &t) || !nearly_equal(to_matrix(t), m)) && warnings)
            warnings->push_back("node '" + node.name +
                                "' has a matrix that is not a TRS transform");
        return t;
    }
    if (node.translation.size() == 3)
        t.translation = glm::vec3(node.translation[0], node.translation[1], node.translation[2]);
    if (node.rotation.size() == 4) {
        const glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                          float(node.rotation[2]));
        const float len = glm::length(q);
        t.rotation = len > 0.0f ? q / len : glm::quat(1, 0, 0, 0);
    }
    if (node.scale.size() == 3) t.scale = glm::vec3(node.scale[0], node.scale[1], node.scale[2]);
    return t;
}

// Parent-first order of all nodes (a forest), rejecting cycles and nodes with two parents.
void build_skeleton(const tinygltf::Model& model, Scene* scene, std::vector<int32_t>* to_skeleton,
                    std::vector<std::string>* warnings) {
    const size_t n = model.nodes.size();
    std::vector<int32_t> parent(n, -1);
    for (size_t i = 0; i < n; ++i)
        for (int c : model.nodes[i].children) {
            if (c < 0 || size_t(c) >= n)
                throw LoadError("node " + std::to_string(i) + " has a child that does not exist");
            if (parent[c] >= 0 || size_t(c) == i)
                throw LoadError("node " + std::to_string(c) + " has more than one parent");
            parent[c] = static_cast<int32_t>(i);
        }
    to_skeleton->assign(n, -1);
    Skeleton& sk = scene->skeleton;
    std::vector<int32_t> stack;
    for (size_t r = n; r-- > 0;)
        if (parent[r] < 0) stack.push_back(static_cast<int32_t>(r));
    while (!stack.empty()) {
        const int32_t g = stack.back();
        stack.pop_back();
        (*to_skeleton)[g] = static_cast<int32_t>(sk.size());
        sk.parents.push_back(parent[g] < 0 ? -1 : (*to_skeleton)[parent[g]]);
        sk.names.push_back(model.nodes[g].name);
        sk.rest.push_back(node_transform(model.nodes[g], warnings));
        scene->source_nodes.push_back(g);
        const auto& children = model.nodes[g].children;
        for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
    }
    if (sk.size() != n) throw LoadError("the node hierarchy has a cycle");
}

std::vector<glm::vec3> to_vec3(const std::vector<float>& f) {
    std::vector<glm::vec3> v(f.size() / 3);
    if (!v.empty()) std::memcpy(v.data(), f.data(), v.size() * sizeof(glm::vec3));
    return v;
}

int attribute(const tinygltf::Primitive& p, const char* name) {
    const auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
}

std::vector<glm::vec3> read_vec3(const tinygltf::Model& model, int accessor, const char* what,
                                 size_t expected_count) {
    if (component_count(model.accessors.at(accessor)) != 3)
        throw LoadError(std::string(what) + " must be VEC3");
    std::vector<glm::vec3> v = to_vec3(read_floats(model, accessor, what));
    if (expected_count != size_t(-1) && v.size() != expected_count)
        throw LoadError(std::string(what) + " has a different count than POSITION");
    return v;
}

std::vector<uint32_t> triangle_indices(const tinygltf::Model& model, const tinygltf::Primitive& p,
                                       size_t vertex_count) {
    std::vector<uint32_t> idx;
    if (p.indices >= 0) {
        idx = read_uints(model, p.indices, "indices");
    } else {
        idx.resize(vertex_count);
        for (size_t i = 0; i < vertex_count; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    for (uint32_t i : idx)
        if (i >= vertex_count) throw LoadError("a primitive has an index past its vertex count");
    std::vector<uint32_t> tris;
    switch (p.mode) {
        case TINYGLTF_MODE_TRIANGLES:
            idx.resize(idx.size() / 3 * 3);
            return idx;
        case TINYGLTF_MODE_TRIANGLE_STRIP:
            for (size_t i = 2; i < idx.size(); ++i) {
                const bool odd = i % 2;
                tris.insert(tris.end(), {idx[i - 2], idx[odd ? i : i - 1], idx[odd ? i - 1 : i]});
            }
            return tris;
        case TINYGLTF_MODE_TRIANGLE_FAN:
            for (size_t i = 2; i < idx.size(); ++i)
                tris.insert(tris.end(), {idx[0], idx[i - 1], idx[i]});
            return tris;
        default:  // points and lines are deformed like any vertex but have no triangles
            return {};
    }
}

std::vector<glm::vec3> area_weighted_normals(const std::vector<glm::vec3>& positions,
                                             const std::vector<uint32_t>& tris) {
    std::vector<glm::vec3> n(positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        const glm::vec3 &a = positions[tris[t]], &b = positions[tris[t + 1]],
                        &c = positions[tris[t + 2]];
        const glm::vec3 face = glm::cross(b - a, c - a);
        n[tris[t]] += face, n[tris[t + 1]] += face, n[tris[t + 2]] += face;
    }
    for (glm::vec3& v : n) {
        const float len = glm::length(v);
        v = len > 0.0f ? v / len : glm::vec3(0.0f, 0.0f, 1.0f);
    }
    return n;
}

void normalize_normals(std::vector<glm::vec3>& normals) {
    for (glm::vec3& v : normals) {
        const float len = glm::length(v);
        if (len > 0.0f) v /= len;
    }
}

// TANGENT as glTF defines it: xyz unit, w the sign of the bitangent. Exporters round both, so
// xyz is made perpendicular to the normal again, any perpendicular where it is degenerate.
std::vector<glm::vec4> read_tangents(const tinygltf::Model& model, int accessor,
                                     const std::vector<glm::vec3>& normals,
                                     const std::string& where) {
    if (component_count(model.accessors.at(accessor)) != 4)
        throw LoadError(where + " has a TANGENT that is not VEC4");
    const std::vector<float> t = read_floats(model, accessor, "TANGENT");
    if (t.size() != normals.size() * 4)
        throw LoadError(where + " has TANGENT with a different count than POSITION");
    std::vector<glm::vec4> out(normals.size());
    for (size_t v = 0; v < normals.size(); ++v) {
        const glm::vec3& n = normals[v];
        glm::vec3 xyz = glm::vec3(t[4 * v], t[4 * v + 1], t[4 * v + 2]);
        xyz -= glm::dot(xyz, n) * n;
        const float len = glm::length(xyz);
        if (!(len > 1e-12f)) {  // also NaN: any unit vector perpendicular to n
            xyz = glm::cross(n, std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0));
            xyz /= glm::length(xyz);
        } else {
            xyz /= len;
        }
        out[v] = glm::vec4(xyz, t[4 * v + 3] < 0.0f ? -1.0f : 1.0f);
    }
    return out;
}

// JOINTS_n / WEIGHTS_n sets, renormalized so each vertex's weights sum to 1 (as three.js does).
void read_influences(const tinygltf::Model& model, const tinygltf::Primitive& p, Primitive* out,
                     const std::string& where, std::vector<std::string>* warnings) {
    const size_t n = out->positions.size();
    uint32_t sets = 0;
    while (attribute(p, ("JOINTS_" + std::to_string(sets)).c_str()) >= 0 &&
           attribute(p, ("WEIGHTS_" + std::to_string(sets)).c_str()) >= 0)
        ++sets;
    if (sets == 0) return;
    if (sets > 2) {
        if (warnings)
            warnings->push_back(where +
                                " has more than 8 influences per vertex; extra sets are ignored");
        sets = 2;
    }
    out->influences = 4 * sets;
    out->joints.assign(n * out->influences, 0);
    out->weights.assign(n * out->influences, 0.0f);
    for (uint32_t s = 0; s < sets; ++s) {
        const std::string js = "JOINTS_" + std::to_string(s), ws = "WEIGHTS_" + std::to_string(s);
        const int ja = attribute(p, js.c_str()), wa = attribute(p, ws.c_str());
        if (component_count(model.accessors.at(ja)) != 4 ||
            component_count(model.accessors.at(wa)) != 4)
            throw LoadError(where + " has " + js + " or " + ws + " that is not VEC4");
        const std::vector<uint32_t> j = read_uints(model, ja, js.c_str());
        const std::vector<float> w = read_floats(model, wa, ws.c_str());
        if (j.size() != n * 4 || w.size() != n * 4)
            throw LoadError(where + " has " + js + " or " + ws +
                            " with a different count than POSITION");
        for (size_t v = 0; v < n; ++v)
            for (size_t k = 0; k < 4; ++k) {
                if (j[v * 4 + k] > 0xffff)
                    throw LoadError(where + " has a joint index above 65535");
                out->joints[v * out->influences + s * 4 + k] = static_cast<uint16_t>(j[v * 4 + k]);
                out->weights[v * out->influences + s * 4 + k] = std::max(w[v * 4 + k], 0.0f);
            }
    }
    size_t renormalized = 0, unweighted = 0;
    for (size_t v = 0; v < n; ++v) {
        float* w = &out->weights[v * out->influences];
        float sum = 0.0f;
        for (uint32_t k = 0; k < out->influences; ++k) sum += w[k];
        if (sum <= 0.0f) {
            w[0] = 1.0f;
            ++unweighted;
        } else if (std::abs(sum - 1.0f) > 1e-6f) {
            for (uint32_t k = 0; k < out->influences; ++k) w[k] /= sum;
            ++renormalized;
        }
        // Unweighted slots may hold any index (exporters leave garbage there): point them at the
        // vertex's heaviest joint, so only joints that carry weight must exist in the skin.
        uint16_t* j = &out->joints[v * out->influences];
        const auto heaviest = std::max_element(w, w + out->influences) - w;
        for (uint32_t k = 0; k < out->influences; ++k)
            if (w[k] == 0.0f) j[k] = j[heaviest];
    }
    if (warnings && renormalized)
        warnings->push_back(where + ": renormalized skin weights of " +
                            std::to_string(renormalized) +
                            " vertices whose weights did not sum to 1");
    if (warnings && unweighted)
        warnings->push_back(where + ": " + std::to_string(unweighted) +
                            " vertices have no skin weight; they follow the skin's first joint");
}

Primitive read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& p,
                         const std::string& where, std::vector<std::string>* warnings) {
    Primitive out;
    const int pos = attribute(p, "POSITION");
    if (pos < 0) throw LoadError(where + " has no POSITION attribute");
    out.positions = read_vec3(model, pos, "POSITION", size_t(-1));
    const size_t n = out.positions.size();
    out.indices = triangle_indices(model, p, n);
    if (const int a = attribute(p, "NORMAL"); a >= 0) {
        out.normals = read_vec3(model, a, "NORMAL", n);
        normalize_normals(out.normals);
        // Without NORMAL, glTF has the tangents ignored along with it.
        if (const int t = attribute(p, "TANGENT"); t >= 0)
            out.tangents = read_tangents(model, t, out.normals, where);
    } else {
        out.normals = area_weighted_normals(out.positions, out.indices);
    }
    if (const int a = attribute(p, "TEXCOORD_0"); a >= 0) {
        const std::vector<float> uv = read_floats(model, a, "TEXCOORD_0");
        if (uv.size() != n * 2)
            throw LoadError(where + " has TEXCOORD_0 with a different count than POSITION");
        out.uvs.resize(n);
        std::memcpy(out.uvs.data(), uv.data(), uv.size() * sizeof(float));
    }
    read_influences(model, p, &out, where, warnings);
    for (const auto& target : p.targets) {
        MorphTarget t;
        for (const auto& [name, accessor] : target) {
            if (name == "POSITION") t.positions = read_vec3(model, accessor, "morph POSITION", n);
            if (name == "NORMAL") t.normals = read_vec3(model, accessor, "morph NORMAL", n);
            if (name == "TANGENT" && !out.tangents.empty())
                t.tangents = read_vec3(model, accessor, "morph TANGENT", n);
        }
        out.targets.push_back(std::move(t));
    }
    out.material = p.material;
    return out;
}

std::vector<Mesh> read_meshes(const tinygltf::Model& model, std::vector<std::string>* warnings) {
    std::vector<Mesh> meshes;
    for (size_t m = 0; m < model.meshes.size(); ++m) {
        const tinygltf::Mesh& src = model.meshes[m];
        Mesh mesh;
        mesh.name = src.name;
        for (size_t p = 0; p < src.primitives.size(); ++p) {
            const std::string where = "mesh " + std::to_string(m) + " ('" + src.name +
                                      "') primitive " + std::to_string(p);
            mesh.primitives.push_back(read_primitive(model, src.primitives[p], where, warnings));
            if (mesh.primitives.back().targets.size() != mesh.primitives.front().targets.size())
                throw LoadError(where +
                                " has a different number of morph targets than primitive 0");
        }
        const size_t targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
        mesh.default_weights.assign(targets, 0.0f);
        for (size_t t = 0; t < std::min(targets, src.weights.size()); ++t)
            mesh.default_weights[t] = static_cast<float>(src.weights[t]);
        meshes.push_back(std::move(mesh));
    }
    return meshes;
}

std::vector<Skin> read_skins(const tinygltf::Model& model,
                             const std::vector<int32_t>& to_skeleton) {
    std::vector<Skin> skins;
    for (size_t s = 0; s < model.skins.size(); ++s) {
        const tinygltf::Skin& src = model.skins[s];
        const std::string where = "skin " + std::to_string(s) + " ('" + src.name + "')";
        Skin skin;
        skin.name = src.name;
        for (int j : src.joints) {
            if (j < 0 || size_t(j) >= to_skeleton.size())
                throw LoadError(where + " names a joint node that does not exist");
            skin.joints.push_back(to_skeleton[j]);
        }
        if (skin.joints.empty()) throw LoadError(where + " has no joints");
        skin.inverse_binds.assign(skin.joints.size(), glm::mat4(1.0f));
        if (src.inverseBindMatrices >= 0) {
            const std::vector<float> m =
                read_floats(model, src.inverseBindMatrices, "inverseBindMatrices");
            if (model.accessors[src.inverseBindMatrices].type != TINYGLTF_TYPE_MAT4 ||
                m.size() != skin.joints.size() * 16)
                throw LoadError(where + " needs one MAT4 inverse bind matrix per joint");
            for (size_t j = 0; j < skin.joints.size(); ++j)
                skin.inverse_binds[j] = glm::make_mat4(&m[16 * j]);
        }
        skins.push_back(std::move(skin));
    }
    return skins;
}

void read_instances(const tinygltf::Model& model, const std::vector<int32_t>& to_skeleton,
                    Scene* scene) {
    // In skeleton order, so instances of parents come first and output order is stable.
    for (size_t i = 0; i < scene->source_nodes.size(); ++i) {
        const int32_t g = scene->source_nodes[i];
        const tinygltf::Node& node = model.nodes[g];
        if (node.mesh < 0) continue;
        const std::string where = "node " + std::to_string(g) + " ('" + node.name + "')";
        if (size_t(node.mesh) >= scene->meshes.size())
            throw LoadError(where + " uses a mesh that does not exist");
        if (node.skin >= 0 && size_t(node.skin) >= scene->skins.size())
            throw LoadError(where + " uses a skin that does not exist");
        MeshInstance inst;
        inst.node = to_skeleton[g];
        inst.mesh = node.mesh;
        inst.skin = node.skin;
        const Mesh& mesh = scene->meshes[node.mesh];
        for (const Primitive& p : mesh.primitives) {
            if (inst.skin < 0) continue;
            if (p.influences == 0)
                throw LoadError(where + " is skinned but its mesh has no JOINTS_0/WEIGHTS_0");
            const size_t joints = scene->skins[inst.skin].joints.size();
            for (uint16_t j : p.joints)
                if (j >= joints)
                    throw LoadError(where + " has a vertex joint index past the end of its skin");
        }
        inst.weights_offset = static_cast<uint32_t>(scene->rest_weights.size());
        inst.weights_count = static_cast<uint32_t>(mesh.default_weights.size());
        for (size_t t = 0; t < mesh.default_weights.size(); ++t)
            scene->rest_weights.push_back(t < node.weights.size() ? float(node.weights[t])
                                                                  : mesh.default_weights[t]);
        scene->instances.push_back(inst);
    }
}

bool read_file(const std::string& path, std::vector<uint8_t>* bytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return !in.bad();
}

std::string display_name(const std::string& path) {
    return path.empty() ? "<memory>" : path;
}

bool read_input(const std::string& path, std::vector<uint8_t>* bytes, std::string* error) {
    std::error_code ec;
    if (!std::filesystem::is_directory(path, ec) && read_file(path, bytes)) return true;
    *error = display_name(path) + ": cannot read the file.";
    return false;
}

// Where a .gltf's external buffers are looked up.
std::string folder_of(const std::string& path) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    return dir.empty() ? "." : dir;
}

// The extensions the file requires, from its JSON alone: a file that requires one sweepskin lacks
// may be unreadable to tinygltf too, and the extension is then the better reason to give.
std::vector<std::string> required_extensions_in_json(const std::vector<uint8_t>& bytes) {
    const std::string_view text = json_text(bytes);
    const nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
    std::vector<std::string> required;
    if (!doc.is_object() || !doc.contains("extensionsRequired")) return required;
    for (const nlohmann::json& ext : doc["extensionsRequired"])
        if (ext.is_string()) required.push_back(ext.get<std::string>());
    return required;
}

}  // namespace

const std::vector<std::string>& supported_required_extensions() {
    static const std::vector<std::string> list = {
        "KHR_mesh_quantization",   "KHR_draco_mesh_compression",
        "EXT_meshopt_compression", "KHR_texture_transform",
        "KHR_materials_unlit",     "KHR_materials_emissive_strength",
        "KHR_texture_basisu",      "EXT_texture_webp"};
    return list;
}

bool load(const std::string& path, Scene* scene, std::string* error,
          std::vector<std::string>* warnings) {
    std::vector<uint8_t> bytes;
    if (!read_input(path, &bytes, error)) return false;
    return load_from_memory(bytes, path, folder_of(path), scene, error, warnings);
}

namespace {

// load_from_memory into asset->scene, and where `baked` is given the sweep the file carries
// (sweep_extension.h) too, `*baked` saying whether it carries one.
bool load_gltf(const std::vector<uint8_t>& bytes, const std::string& name,
               const std::string& base_dir, SweepAsset* asset, bool* baked, std::string* error,
               std::vector<std::string>* warnings) {
    const std::string shown = display_name(name);
    // Name the file in this load's warnings only; the caller may collect several files' worth.
    const size_t earlier_warnings = warnings ? warnings->size() : 0;
    auto name_new_warnings = [&] {
        if (!warnings) return;
        for (size_t i = earlier_warnings; i < warnings->size(); ++i)
            (*warnings)[i] = shown + ": " + (*warnings)[i] + ".";
    };
    try {
        if (bytes.empty()) throw LoadError("the file is empty");
        if (is_glb(bytes)) check_glb_chunks(bytes);
        std::vector<uint8_t> prepared;
        const std::vector<uint8_t>& input =
            prepare_for_tinygltf(bytes, &prepared) ? prepared : bytes;
        if (input.size() > 0xffffffffu) throw LoadError("the file is larger than 4 GiB");
        tinygltf::TinyGLTF reader;
        reader.SetImageLoader(skip_image, nullptr);
        tinygltf::Model model;
        std::string err, warn;
        const auto size = static_cast<unsigned int>(input.size());
        const bool ok =
            is_glb(input)
                ? reader.LoadBinaryFromMemory(&model, &err, &warn, input.data(), size, base_dir)
                : reader.LoadASCIIFromString(&model, &err, &warn,
                                             reinterpret_cast<const char*>(input.data()), size,
                                             base_dir);
        if (!ok) {
            check_required_extensions(required_extensions_in_json(input));
            const std::string reason = as_clause(err);
            throw LoadError("is not a valid glTF file" +
                            (reason.empty() ? "" : " (" + reason + ")"));
        }
        check_required_extensions(model.extensionsRequired);
        decompress(&model);
        Scene out;
        out.source = name;
        std::vector<int32_t> to_skeleton;
        build_skeleton(model, &out, &to_skeleton, warnings);
        out.meshes = read_meshes(model, warnings);
        out.skins = read_skins(model, to_skeleton);
        read_instances(model, to_skeleton, &out);
        out.clips = read_clips(model, to_skeleton, out, warnings);
        SweepAsset loaded;
        loaded.scene = std::move(out);
        const bool read =
            !baked || read_sweep_extension(input, model, shown, &loaded, baked, error);
        if (read) *asset = std::move(loaded);
        name_new_warnings();
        return read;
    } catch (const std::exception& e) {
        *error = shown + ": " + e.what() + ".";
        name_new_warnings();
        return false;
    }
}

}  // namespace

bool load_from_memory(const std::vector<uint8_t>& bytes, const std::string& name,
                      const std::string& base_dir, Scene* scene, std::string* error,
                      std::vector<std::string>* warnings) {
    SweepAsset asset;
    if (!load_gltf(bytes, name, base_dir, &asset, nullptr, error, warnings)) return false;
    *scene = std::move(asset.scene);
    return true;
}

bool load_character(const std::string& path, SweepAsset* asset, bool* baked, std::string* error,
                    std::vector<std::string>* warnings) {
    std::vector<uint8_t> bytes;
    if (!read_input(path, &bytes, error)) return false;
    return load_character_from_memory(bytes, path, asset, baked, error, warnings);
}

bool load_character_from_memory(Span<const uint8_t> bytes, const std::string& name,
                                SweepAsset* asset, bool* baked, std::string* error,
                                std::vector<std::string>* warnings) {
    *baked = bytes.size >= 8 && std::memcmp(bytes.data, "SWEEPSK", 8) == 0;
    *asset = SweepAsset();
    if (*baked) return deserialize_asset(bytes, name, asset, error);
    return load_gltf(std::vector<uint8_t>(bytes.begin(), bytes.end()), name, folder_of(name), asset,
                     baked, error, warnings);
}

}  // namespace sweepskin::gltf
