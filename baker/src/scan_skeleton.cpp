// Paper §4.1 "a simple skeleton structure is then constructed based on these feature points":
// the rig's joints become a node hierarchy with frames (local +Y along the bone, local +X the
// elbow's or knee's bend axis), and the scan a mesh skinned to it by distance to the bones, so
// that whatever is not a limb (torso, head, hands, feet) follows the skeleton smoothly.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "feature_points.h"
#include "sweepskin/baker/scan.h"

namespace sweepskin::baker {
namespace {

constexpr int kInfluences = 4;

// Rotation whose +Y is `along` and whose +X is `bend` made perpendicular to it.
glm::quat frame(const glm::vec3& along, const glm::vec3& bend) {
    const glm::vec3 y = glm::normalize(along);
    glm::vec3 x = bend - glm::dot(bend, y) * y;
    if (glm::length(x) < 1e-4f) {  // bend along the bone: any perpendicular
        x = std::abs(y.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        x -= glm::dot(x, y) * y;
    }
    x = glm::normalize(x);
    return glm::quat_cast(glm::mat3(x, y, glm::cross(x, y)));
}

glm::vec3 closest_on_segment(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 ab = b - a;
    const float len2 = glm::dot(ab, ab);
    return a + (len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f) * ab;
}

struct BadRig {
    std::string what;
};

}  // namespace

bool make_scan_scene(const ScanGeometry& scan, const Rig& rig, Scene* scene, std::string* error) {
    try {
        Scene out;
        out.source = scan.source;
        // Nodes in the rig's order: parents must come first.
        const size_t n = rig.joints.size();
        std::vector<glm::vec3> at(n);
        for (size_t i = 0; i < n; ++i) {
            const RigJoint& j = rig.joints[i];
            int32_t parent = -1;
            if (!j.parent.empty()) {
                parent = out.skeleton.find(j.parent);
                if (parent < 0)
                    throw BadRig{"joint \"" + j.name + "\" has parent \"" + j.parent +
                                 "\", which is not listed before it"};
            } else if (i > 0) {
                throw BadRig{"joint \"" + j.name + "\" is a second root"};
            }
            if (out.skeleton.find(j.name) >= 0)
                throw BadRig{"joint \"" + j.name + "\" appears twice"};
            out.skeleton.parents.push_back(parent);
            out.skeleton.names.push_back(j.name);
            at[i] = j.position;
        }
        const char* limbs[2][3] = {{"shoulder", "elbow", "wrist"}, {"hip", "knee", "ankle"}};
        for (const char* side : {"_left", "_right"})
            for (auto& chain : limbs)
                for (int k = 0; k < 3; ++k) {
                    const std::string name = std::string(chain[k]) + side;
                    const int32_t j = out.skeleton.find(name);
                    if (j < 0) throw BadRig{"the rig has no joint \"" + name + "\""};
                    if (k > 0 && out.skeleton.parents[j] !=
                                     out.skeleton.find(std::string(chain[k - 1]) + side))
                        throw BadRig{"joint \"" + name + "\" is not the child of \"" +
                                     chain[k - 1] + side + "\""};
                }
        // Body axes and the limb cuts from the rig's up and feature points; elbows bend
        // forward, knees backward.
        BodyAxes axes;
        FeaturePoints fp;
        std::string why;
        if (!rig_body(rig, &axes, &fp, &why)) throw BadRig{why};
        const glm::vec3 up = axes.up, forward = axes.forward, left = axes.left;
        const float span = glm::distance(fp.shoulder[0], fp.shoulder[1]);
        // Frames: +Y towards the first child (or the parent's direction for leaves).
        std::vector<glm::quat> rotation(n);
        std::vector<glm::mat4> model(n);
        for (size_t i = 0; i < n; ++i) {
            int32_t child = -1;
            for (size_t c = i + 1; c < n && child < 0; ++c)
                if (out.skeleton.parents[c] == int32_t(i)) child = int32_t(c);
            const int32_t parent = out.skeleton.parents[i];
            glm::vec3 along = child >= 0 ? at[child] - at[i] : glm::vec3(0.0f);
            if (glm::length(along) < 1e-6f * span)
                along = parent >= 0 ? rotation[parent] * glm::vec3(0, 1, 0) : up;
            const std::string& name = out.skeleton.names[i];
            const bool arm = name.rfind("shoulder", 0) == 0 || name.rfind("elbow", 0) == 0 ||
                             name.rfind("wrist", 0) == 0;
            const bool leg = name.rfind("hip", 0) == 0 || name.rfind("knee", 0) == 0 ||
                             name.rfind("ankle", 0) == 0;
            const glm::vec3 bend = arm   ? glm::cross(along, forward)
                                   : leg ? glm::cross(along, -forward)
                                         : left;
            rotation[i] = frame(along, bend);
            model[i] = glm::translate(glm::mat4(1.0f), at[i]) * glm::mat4_cast(rotation[i]);
            Transform local;
            const glm::mat4 rel = parent >= 0 ? glm::inverse(model[parent]) * model[i] : model[i];
            local.translation = glm::vec3(rel[3]);
            local.rotation = glm::normalize(
                parent >= 0 ? glm::inverse(rotation[parent]) * rotation[i] : rotation[i]);
            out.skeleton.rest.push_back(local);
        }

        Skin skin;
        for (size_t i = 0; i < n; ++i) {
            skin.joints.push_back(int32_t(i));
            skin.inverse_binds.push_back(glm::inverse(model[i]));
        }
        out.skins.push_back(skin);

        // Skin weights (paper §4.1: torso, arms and legs apart): each bone (parent -> child)
        // pulls the vertices of its part to the parent joint with 1 / (d^2 + e^2)^2. Across a
        // limb's cut, within two root radii of its root joint, the limb's first bone and the
        // torso bone ending at the root pull on both sides, fading with the distance to the
        // root, so the skin blends there; the four strongest joints keep their share.
        const BodySamples body = to_body(surface_samples(scan), axes);
        std::vector<glm::vec3> vertices(scan.positions.size());
        for (size_t v = 0; v < vertices.size(); ++v) vertices[v] = axes.to_body(scan.positions[v]);
        std::vector<uint8_t> part(vertices.size(), 0);  // 0 torso, 1 + limb (limbs[] order)
        const char* roots[4] = {"shoulder_left", "shoulder_right", "hip_left", "hip_right"};
        float radius[4];
        for (int l = 0; l < 4; ++l) {
            const std::vector<char> in = in_limb(body, fp, l < 2, l % 2, vertices);
            for (size_t v = 0; v < vertices.size(); ++v)
                if (in[v] && !part[v]) part[v] = uint8_t(1 + l);
            radius[l] =
                l < 2 ? 0.5f * glm::distance(fp.armpit[l], fp.shoulder[l])
                      : glm::distance(axes.to_body(at[out.skeleton.find(roots[l])]), fp.crotch);
        }
        // Each joint's part, and the limb whose root it is.
        int32_t root_index[4];
        for (int l = 0; l < 4; ++l) root_index[l] = out.skeleton.find(roots[l]);
        std::vector<int> joint_part(n, 0), root_of(n, -1);
        for (size_t i = 0; i < n; ++i)
            for (int l = 0; l < 4; ++l) {
                if (int32_t(i) == root_index[l]) root_of[i] = l;
                for (int32_t a = int32_t(i); a >= 0; a = out.skeleton.parents[a])
                    if (a == root_index[l]) joint_part[i] = 1 + l;
            }
        const float e2 = 1e-4f * body.height * body.height;
        Primitive prim;
        prim.positions = scan.positions;
        prim.influences = kInfluences;
        prim.joints.resize(prim.positions.size() * kInfluences);
        prim.weights.resize(prim.positions.size() * kInfluences);
        std::vector<float> pull(n);
        std::vector<uint16_t> order(n);
        for (size_t v = 0; v < prim.positions.size(); ++v) {
            const glm::vec3& q = prim.positions[v];
            std::fill(pull.begin(), pull.end(), 0.0f);
            for (size_t c = 1; c < n; ++c) {
                const int32_t j = out.skeleton.parents[c];
                float share = joint_part[j] == part[v] ? 1.0f : 0.0f;
                int l = -1;  // the limb whose cut this bone pulls across
                if (part[v] == 0 && root_of[j] >= 0) l = root_of[j];
                if (part[v] > 0 && joint_part[j] == 0 && int32_t(c) == root_index[part[v] - 1])
                    l = part[v] - 1;
                if (l >= 0) {
                    const float t =
                        std::clamp(1.0f - glm::distance(q, at[root_index[l]]) / (2.0f * radius[l]),
                                   0.0f, 1.0f);
                    share = t * t;
                }
                if (share == 0.0f) continue;
                const float d = glm::distance(q, closest_on_segment(q, at[j], at[c]));
                pull[j] = std::max(pull[j], share / ((d * d + e2) * (d * d + e2)));
            }
            for (size_t i = 0; i < n; ++i) order[i] = uint16_t(i);
            std::partial_sort(order.begin(), order.begin() + std::min<size_t>(kInfluences, n),
                              order.end(), [&](uint16_t a, uint16_t b) {
                                  return pull[a] != pull[b] ? pull[a] > pull[b] : a < b;
                              });
            float sum = 0;
            for (int k = 0; k < kInfluences && size_t(k) < n; ++k) sum += pull[order[k]];
            for (int k = 0; k < kInfluences; ++k) {
                const bool used = size_t(k) < n && sum > 0;
                prim.joints[v * kInfluences + k] = used ? order[k] : 0;
                prim.weights[v * kInfluences + k] = used ? pull[order[k]] / sum : 0.0f;
            }
        }
        // Normals: the file's, else area-weighted face normals, else away from the nearest bone.
        prim.normals = scan.normals;
        if (prim.normals.empty()) {
            prim.normals.assign(prim.positions.size(), glm::vec3(0.0f));
            for (const auto& f : scan.faces) {
                const glm::vec3 nrm = glm::cross(prim.positions[f[1]] - prim.positions[f[0]],
                                                 prim.positions[f[2]] - prim.positions[f[0]]);
                for (uint32_t k : f) prim.normals[k] += nrm;
            }
            for (size_t v = 0; v < prim.positions.size(); ++v) {
                if (glm::length(prim.normals[v]) > 0) continue;
                float best = INFINITY;
                for (size_t c = 1; c < n; ++c) {
                    const glm::vec3 q = prim.positions[v];
                    const glm::vec3 away =
                        q - closest_on_segment(q, at[out.skeleton.parents[c]], at[c]);
                    if (glm::length(away) < best) best = glm::length(away), prim.normals[v] = away;
                }
            }
        }
        for (glm::vec3& nrm : prim.normals) nrm = glm::length(nrm) > 0 ? glm::normalize(nrm) : up;
        for (const auto& f : scan.faces)
            prim.indices.insert(prim.indices.end(), f.begin(), f.end());
        Mesh mesh;
        mesh.name = "scan";
        mesh.primitives.push_back(std::move(prim));
        out.meshes.push_back(std::move(mesh));
        out.instances.push_back({0, 0, 0, 0, 0});
        for (size_t i = 0; i < n; ++i) out.source_nodes.push_back(int32_t(i));
        *scene = std::move(out);
    } catch (const BadRig& e) {
        *error = scan.source + ": " + e.what + ".";
        return false;
    }
    return true;
}

}  // namespace sweepskin::baker
