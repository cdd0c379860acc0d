#include "synthetic_character.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace sweepskin::testing {
namespace {

constexpr float kPi = 3.14159265f;

// What the humanoids differ in: bone lengths and thickness (arms, legs) and how finely the
// limbs are meshed.
struct Proportions {
    float arm_bone = 0.28f, leg_bone = 0.42f;
    float arm_a = 0.05f, arm_b = 0.04f, leg_a = 0.07f, leg_b = 0.06f;
    int rings = 40, ring_vertices = 24;  // per limb
    bool plated_arms = false;            // add_plated_limb for the arms
};

int add_node(Scene& s, int parent, const std::string& name, glm::vec3 translation) {
    s.skeleton.parents.push_back(parent);
    s.skeleton.names.push_back(name);
    Transform t;
    t.translation = translation;
    s.skeleton.rest.push_back(t);
    s.source_nodes.push_back(int32_t(s.source_nodes.size()));
    return int(s.skeleton.size()) - 1;
}

struct Influence {
    int joint[2];
    float weight;  // of joint[0]
};

void add_vertex(Primitive& p, glm::vec3 position, glm::vec3 normal, Influence inf) {
    p.positions.push_back(position);
    p.normals.push_back(glm::normalize(normal));
    p.joints.insert(p.joints.end(), {uint16_t(inf.joint[0]), uint16_t(inf.joint[1]), 0, 0});
    p.weights.insert(p.weights.end(), {inf.weight, 1.0f - inf.weight, 0, 0});
}

// A tube from `from` along the unit `dir` for `length`: `rings` + 1 rings of `ring_vertices`,
// elliptical with semi-axes (a, b) and a bump that the displacement lattice must carry, each ring
// weighted by influence_at(its distance along).
template <typename InfluenceAt>
void add_tube(Primitive& p, glm::vec3 from, glm::vec3 dir, float length, float a, float b,
              int rings, int ring_vertices, InfluenceAt influence_at) {
    const glm::vec3 x = std::abs(dir.y) > 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 ex = glm::normalize(x - glm::dot(x, dir) * dir), ey = glm::cross(dir, ex);
    const uint32_t first = uint32_t(p.positions.size());
    for (int r = 0; r <= rings; ++r) {
        const float t = length * float(r) / float(rings);
        for (int k = 0; k < ring_vertices; ++k) {
            const float phi = 2.0f * kPi * float(k) / float(ring_vertices);
            const float bump = 1.0f + 0.08f * std::sin(3.0f * phi) * std::sin(kPi * t / length);
            const glm::vec3 radial = a * bump * std::cos(phi) * ex + b * bump * std::sin(phi) * ey;
            add_vertex(p, from + t * dir + radial, radial, influence_at(t));
        }
    }
    for (int r = 0; r < rings; ++r)
        for (int k = 0; k < ring_vertices; ++k) {
            const uint32_t a0 = first + uint32_t(r * ring_vertices + k),
                           a1 = first + uint32_t(r * ring_vertices + (k + 1) % ring_vertices);
            p.indices.insert(p.indices.end(),
                             {a0, a1, a1 + uint32_t(ring_vertices), a0,
                              a1 + uint32_t(ring_vertices), a0 + uint32_t(ring_vertices)});
        }
}

// A hand or foot: a small blob past the end w2 of a limb along `dir`, following the end joint.
void add_end(Primitive& p, int end, int lower, glm::vec3 w2, glm::vec3 dir, float a, float b) {
    const glm::vec3 x = std::abs(dir.y) > 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 ex = glm::normalize(x - glm::dot(x, dir) * dir), ey = glm::cross(dir, ex);
    for (int k = 0; k < 12; ++k) {
        const float phi = 2.0f * kPi * float(k) / 12.0f;
        const glm::vec3 radial = 0.6f * a * std::cos(phi) * ex + 0.6f * b * std::sin(phi) * ey;
        add_vertex(p, w2 + 0.05f * dir + radial, radial, {{end, lower}, 1.0f});
    }
}

// A soft limb along the chain j0 -> j1 -> j2 (world positions w0, w1, w2, straight): one tube
// skinned torso -> upper -> lower -> end, each blended over a short band.
void add_limb(Primitive& p, int torso, const int j[3], glm::vec3 w0, glm::vec3 w1, glm::vec3 w2,
              float a, float b, int rings, int ring_vertices) {
    const glm::vec3 dir = glm::normalize(w2 - w0);
    const float l0 = glm::length(w1 - w0), length = glm::length(w2 - w0);
    add_tube(p, w0, dir, length, a, b, rings, ring_vertices, [&](float t) -> Influence {
        if (t < 0.03f) return {{j[0], torso}, 0.5f + 0.5f * t / 0.03f};
        if (t < l0 - 0.04f) return {{j[0], j[1]}, 1.0f};
        if (t < l0 + 0.04f) return {{j[0], j[1]}, (l0 + 0.04f - t) / 0.08f};
        if (t < length - 0.02f) return {{j[1], j[2]}, 1.0f};
        return {{j[1], j[2]}, 0.5f};
    });
    add_end(p, j[2], j[1], w2, dir, a, b);
}

// A hard-surface limb: a rigid plate on each bone (its own piece, wholly on that bone, clear of
// the joint), and under them a soft boot over the joint blending the two bones.
void add_plated_limb(Primitive& p, const int j[3], glm::vec3 w0, glm::vec3 w1, glm::vec3 w2,
                     float a, float b) {
    const glm::vec3 dir = glm::normalize(w2 - w0);
    const float l0 = glm::length(w1 - w0), l1 = glm::length(w2 - w1), gap = 0.02f, boot = 0.08f;
    const auto on = [](int joint) {
        return [joint](float) { return Influence{{joint, joint}, 1.0f}; };
    };
    add_tube(p, w0, dir, l0 - gap, 1.2f * a, 1.2f * b, 12, 16, on(j[0]));
    add_tube(p, w1 + gap * dir, dir, l1 - gap, 1.2f * a, 1.2f * b, 12, 16, on(j[1]));
    add_tube(p, w1 - boot * dir, dir, 2.0f * boot, a, b, 8, 16, [&](float t) {
        return Influence{{j[0], j[1]}, 0.95f - 0.9f * t / (2.0f * boot)};
    });
    add_end(p, j[2], j[1], w2, dir, a, b);
}

}  // namespace

CharacterNames blender_names() {
    return {{{{"upperarm.l", "lowerarm.l", "hand.l"},
              {"upperarm.r", "lowerarm.r", "hand.r"},
              {"thigh.l", "calf.l", "foot.l"},
              {"thigh.r", "calf.r", "foot.r"}}}};
}

namespace {

Scene make_humanoid(const CharacterNames& names, const Proportions& shape) {
    Scene s;
    s.source = "synthetic.glb";
    const int pelvis = add_node(s, -1, "pelvis", glm::vec3(0, 1, 0));
    const int spine = add_node(s, pelvis, "spine", glm::vec3(0, 0.4f, 0));
    struct Spec {
        int parent;
        glm::vec3 root, bone;  // root offset from the parent, one bone's vector
        float a, b;
    };
    const float arm = shape.arm_bone, leg = shape.leg_bone;
    const Spec specs[4] = {{spine, {0.18f, 0.1f, 0}, {arm, 0, 0}, shape.arm_a, shape.arm_b},
                           {spine, {-0.18f, 0.1f, 0}, {-arm, 0, 0}, shape.arm_a, shape.arm_b},
                           {pelvis, {0.1f, -0.05f, 0}, {0, -leg, 0}, shape.leg_a, shape.leg_b},
                           {pelvis, {-0.1f, -0.05f, 0}, {0, -leg, 0}, shape.leg_a, shape.leg_b}};
    Primitive p;
    p.influences = 4;
    std::vector<glm::vec3> world = {glm::vec3(0, 1, 0), glm::vec3(0, 1.4f, 0)};
    int joints[4][3];
    for (int l = 0; l < 4; ++l) {
        const Spec& sp = specs[l];
        joints[l][0] = add_node(s, sp.parent, names.limbs[l][0], sp.root);
        joints[l][1] = add_node(s, joints[l][0], names.limbs[l][1], sp.bone);
        joints[l][2] = add_node(s, joints[l][1], names.limbs[l][2], sp.bone);
        const glm::vec3 w0 = world[sp.parent] + sp.root;
        world.insert(world.end(), {w0, w0 + sp.bone, w0 + 2.0f * sp.bone});
    }
    // A torso: a box of points on the spine and pelvis.
    for (int i = 0; i < 64; ++i) {
        const glm::vec3 q(0.15f * std::cos(float(i)), 0.05f * float(i % 8),
                          0.1f * std::sin(float(i)));
        add_vertex(p, glm::vec3(0, 1.05f, 0) + q, q, {{i % 2 ? pelvis : spine, pelvis}, 1.0f});
    }
    for (int l = 0; l < 4; ++l)
        if (l < 2 && shape.plated_arms)
            add_plated_limb(p, joints[l], world[joints[l][0]], world[joints[l][1]],
                            world[joints[l][2]], specs[l].a, specs[l].b);
        else
            add_limb(p, specs[l].parent, joints[l], world[joints[l][0]], world[joints[l][1]],
                     world[joints[l][2]], specs[l].a, specs[l].b, shape.rings, shape.ring_vertices);
    Skin skin;
    skin.name = "skin";
    for (size_t n = 0; n < s.skeleton.size(); ++n) {
        skin.joints.push_back(int32_t(n));
        skin.inverse_binds.push_back(glm::translate(glm::mat4(1), -world[n]));
    }
    s.skins = {skin};
    s.meshes = {{"body", {p}, {}}};
    s.instances = {{pelvis, 0, 0, 0, 0}};
    return s;
}

}  // namespace

Scene make_character(const CharacterNames& names) {
    return make_humanoid(names, Proportions());
}

Scene make_chibi_character() {
    Proportions chibi;
    chibi.arm_bone = 0.12f, chibi.leg_bone = 0.15f;
    chibi.arm_a = 0.06f, chibi.arm_b = 0.05f, chibi.leg_a = 0.08f, chibi.leg_b = 0.075f;
    chibi.rings = 4, chibi.ring_vertices = 6;
    Scene s = make_humanoid(blender_names(), chibi);
    s.source = "chibi.glb";
    return s;
}

Scene make_ringed_character(int rings_per_bone) {
    Proportions ringed;
    ringed.rings = 2 * rings_per_bone, ringed.ring_vertices = 12;
    Scene s = make_humanoid(blender_names(), ringed);
    s.source = "ringed" + std::to_string(rings_per_bone) + ".glb";
    return s;
}

Scene make_robot_character() {
    Proportions robot;
    robot.plated_arms = true;
    Scene s = make_humanoid(blender_names(), robot);
    s.source = "robot.glb";
    return s;
}

Scene make_character_with_disagreeing_skins(const glm::mat4& sleeve_offset) {
    Scene s = make_character();
    const Skin body_skin = s.skins[0];
    const Primitive& body = s.meshes[0].primitives[0];
    const int32_t spine = s.skeleton.find("spine");

    Skin hat = body_skin;
    hat.name = "hat";
    for (size_t j = 0; j < hat.joints.size(); ++j)
        if (hat.joints[j] != spine) hat.inverse_binds[j] = glm::mat4(1.0f);
    Primitive brim;
    brim.influences = 1;
    for (const glm::vec3& p :
         {glm::vec3(-0.1f, 1.7f, 0), glm::vec3(0.1f, 1.7f, 0), glm::vec3(0, 1.7f, 0.1f)}) {
        brim.positions.push_back(p), brim.normals.push_back({0, 1, 0});
        brim.joints.push_back(uint16_t(spine)), brim.weights.push_back(1.0f);
    }
    brim.indices = {0, 1, 2};

    // The vertices the left upper and lower arm weight wholly, and the triangles among them.
    const std::vector<int32_t> arm = {s.skeleton.find("upperarm.l"), s.skeleton.find("lowerarm.l")};
    Primitive sleeve;
    sleeve.influences = body.influences;
    std::vector<int64_t> index(body.positions.size(), -1);
    for (size_t v = 0; v < body.positions.size(); ++v) {
        float on_arm = 0.0f;
        for (uint32_t k = 0; k < body.influences; ++k)
            if (std::count(arm.begin(), arm.end(),
                           body_skin.joints[body.joints[v * body.influences + k]]))
                on_arm += body.weights[v * body.influences + k];
        if (on_arm < 0.999f) continue;
        index[v] = int64_t(sleeve.positions.size());
        sleeve.positions.push_back(glm::vec3(sleeve_offset * glm::vec4(body.positions[v], 1.0f)));
        sleeve.normals.push_back(glm::mat3(sleeve_offset) * body.normals[v]);
        for (uint32_t k = 0; k < body.influences; ++k) {
            sleeve.joints.push_back(body.joints[v * body.influences + k]);
            sleeve.weights.push_back(body.weights[v * body.influences + k]);
        }
    }
    for (size_t t = 0; t + 2 < body.indices.size(); t += 3)
        if (index[body.indices[t]] >= 0 && index[body.indices[t + 1]] >= 0 &&
            index[body.indices[t + 2]] >= 0)
            for (int c = 0; c < 3; ++c)
                sleeve.indices.push_back(uint32_t(index[body.indices[t + c]]));
    Skin sleeve_skin = body_skin;
    sleeve_skin.name = "sleeve";
    const glm::mat4 back = glm::inverse(sleeve_offset);
    for (glm::mat4& m : sleeve_skin.inverse_binds) m = m * back;

    s.skins = {hat, body_skin, sleeve_skin};
    s.meshes = {{"hat", {brim}, {}}, s.meshes[0], {"sleeve", {sleeve}, {}}};
    const int32_t pelvis = s.instances[0].node;
    s.instances = {{pelvis, 0, 0, 0, 0}, {pelvis, 1, 1, 0, 0}, {pelvis, 2, 2, 0, 0}};
    return s;
}

}  // namespace sweepskin::testing
