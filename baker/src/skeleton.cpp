#include "skeleton.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

namespace sweepskin::baker {
namespace {

enum class Role { upper_arm, lower_arm, hand, upper_leg, lower_leg, foot };

std::string lower(const std::string& s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

// Side from the name: "left"/"right" anywhere, or an l/r token at either end (".l", "_L",
// "L_", "UpperArmL" with the side as a trailing capital after a lowercase letter).
std::optional<Side> side_of(const std::string& name, std::string* rest) {
    std::string s = lower(name);
    for (auto [word, side] : {std::pair{"left", Side::left}, std::pair{"right", Side::right}}) {
        const size_t at = s.find(word);
        if (at != std::string::npos) {
            *rest = s.erase(at, std::string(word).size());
            return side;
        }
    }
    auto is_sep = [](char c) { return c == '.' || c == '_' || c == '-' || c == ' ' || c == ':'; };
    const size_t n = s.size();
    if (n >= 3 && is_sep(s[n - 2]) && (s[n - 1] == 'l' || s[n - 1] == 'r')) {
        *rest = s.substr(0, n - 2);
        return s[n - 1] == 'l' ? Side::left : Side::right;
    }
    if (n >= 3 && is_sep(s[1]) && (s[0] == 'l' || s[0] == 'r')) {
        *rest = s.substr(2);
        return s[0] == 'l' ? Side::left : Side::right;
    }
    if (name.size() >= 3 && (name.back() == 'L' || name.back() == 'R') &&
        std::islower(static_cast<unsigned char>(name[name.size() - 2]))) {
        *rest = s.substr(0, n - 1);
        return name.back() == 'L' ? Side::left : Side::right;
    }
    return std::nullopt;
}

// Words for each role, most specific first ("leg" alone is Mixamo's lower leg, but a mesh node
// "LegL" next to "LowerLegL" must not win over it).
const std::vector<const char*>& role_words(Role role) {
    // The joint-named rigs of scans (sweepskin rig: shoulder_left, hip_left) come last.
    static const std::vector<const char*> words[] = {{"upperarm", "uparm", "arm", "shoulder"},
                                                     {"lowerarm", "forearm", "elbow"},
                                                     {"hand", "wrist"},
                                                     {"upperleg", "thigh", "upleg", "hip"},
                                                     {"lowerleg", "calf", "shin", "knee", "leg"},
                                                     {"foot", "ankle"}};
    return words[int(role)];
}

// The name's side and its role word (separators, digits and a namespace prefix removed:
// "mixamorig:LeftUpLeg" -> left, "upleg"), or nothing for names without a side.
std::optional<std::pair<Side, std::string>> parse_name(const std::string& name) {
    std::string rest;
    const std::optional<Side> side = side_of(name, &rest);
    if (!side) return std::nullopt;
    if (const size_t colon = rest.rfind(':'); colon != std::string::npos)
        rest = rest.substr(colon + 1);
    std::string base;
    for (char c : rest)
        if (std::isalpha(static_cast<unsigned char>(c))) base += c;
    if (base.find("twist") != std::string::npos || base.find("roll") != std::string::npos)
        return std::nullopt;
    return std::pair(*side, base);
}

bool is_ancestor(const Skeleton& sk, int32_t ancestor, int32_t node) {
    for (int32_t p = sk.parents[node]; p >= 0; p = sk.parents[p])
        if (p == ancestor) return true;
    return false;
}

glm::vec3 position(const BindMesh& mesh, int32_t node) {
    return glm::vec3(mesh.bind_models[node][3]);
}

// The child of `node` whose subtree holds the most joints: the chain continues through it.
int32_t main_child(const Skeleton& sk, const std::vector<char>& is_joint, int32_t node) {
    int32_t best = -1;
    size_t best_count = 0;
    for (size_t c = size_t(node) + 1; c < sk.size(); ++c) {
        if (sk.parents[c] != node) continue;
        size_t count = 0;
        for (size_t d = c; d < sk.size(); ++d)
            if ((d == c || is_ancestor(sk, int32_t(c), int32_t(d))) && is_joint[d]) ++count;
        if (count > best_count) best = int32_t(c), best_count = count;
    }
    return best;
}

// The child of `node` farthest from it: the bone's tip (Blender's "_end" leaves included).
// Children within 1e-4 of the farthest distance tie and the first in node order wins: a file
// rewritten by another tool (gltfpack folds its quantization into the inverse bind matrices)
// rounds RobotExpressive's three equally long palms differently, and must keep the same tip.
int32_t farthest_child(const Skeleton& sk, const BindMesh& mesh, int32_t node) {
    constexpr float kTie = 1e-4f;
    int32_t best = -1;
    float best_distance = 0.0f;
    for (size_t c = size_t(node) + 1; c < sk.size(); ++c) {
        if (sk.parents[c] != node) continue;
        const float d = glm::distance(position(mesh, int32_t(c)), position(mesh, node));
        if (d > best_distance * (1.0f + kTie)) best = int32_t(c), best_distance = d;
    }
    return best;
}

std::vector<LimbChain> limbs_from_names(const Skeleton& sk, const BindMesh& mesh) {
    std::vector<std::optional<std::pair<Side, std::string>>> parsed;
    for (const std::string& name : sk.names) parsed.push_back(parse_name(name));
    std::vector<LimbChain> found;
    for (LimbKind kind : {LimbKind::arm, LimbKind::leg})
        for (Side side : {Side::left, Side::right}) {
            const bool arm = kind == LimbKind::arm;
            const Role roles[3] = {arm ? Role::upper_arm : Role::upper_leg,
                                   arm ? Role::lower_arm : Role::lower_leg,
                                   arm ? Role::hand : Role::foot};
            int32_t joints[3] = {-1, -1, -1};
            for (int r = 0; r < 3; ++r) {
                if (r > 0 && joints[r - 1] < 0) break;
                for (const char* word : role_words(roles[r])) {
                    for (size_t i = 0; i < sk.size() && joints[r] < 0; ++i)
                        if (parsed[i] && parsed[i]->first == side && parsed[i]->second == word &&
                            (r == 0 || is_ancestor(sk, joints[r - 1], int32_t(i))))
                            joints[r] = int32_t(i);
                    if (joints[r] >= 0) break;
                }
            }
            std::string reason = "joint names";
            if (joints[0] >= 0 && joints[1] >= 0 && joints[2] < 0) {
                // No wrist/ankle below the elbow/knee (RobotExpressive): the bone's tip ends it.
                joints[2] = farthest_child(sk, mesh, joints[1]);
                reason = "joint names, the end at the tip of the lower bone";
            }
            if (joints[0] < 0 || joints[1] < 0 || joints[2] < 0) continue;
            found.push_back({kind,
                             side,
                             {joints[0], joints[1], joints[2]},
                             reason + " ('" + sk.names[joints[0]] + "', '" + sk.names[joints[1]] +
                                 "', '" + sk.names[joints[2]] + "')"});
        }
    return found;
}

int depth(const Skeleton& sk, int32_t node) {
    int d = 0;
    for (int32_t p = sk.parents[node]; p >= 0; p = sk.parents[p]) ++d;
    return d;
}

// Without usable names: a limb is a parent -> child -> grandchild triple of joints whose two bones
// have similar lengths and are nearly in line, and limbs come in mirrored pairs of equal length.
// The two longest disjoint pairs are the arms and the legs; the legs hang closer to the root.
std::vector<LimbChain> limbs_from_topology(const Skeleton& sk, const BindMesh& mesh,
                                           const std::vector<char>& is_joint) {
    struct Candidate {
        int32_t j[3];
        float bones[2];
    };
    std::vector<Candidate> candidates;
    for (size_t b = 0; b < sk.size(); ++b) {
        const int32_t a = sk.parents[b];
        if (a < 0 || !is_joint[a] || !is_joint[b]) continue;
        const int32_t c = main_child(sk, is_joint, int32_t(b));
        if (c < 0) continue;
        const glm::vec3 pa = position(mesh, a), pb = position(mesh, int32_t(b)),
                        pc = position(mesh, c);
        const float l0 = glm::length(pb - pa), l1 = glm::length(pc - pb);
        if (l0 <= 0 || l1 <= 0 || l0 / l1 > 1.8f || l1 / l0 > 1.8f) continue;
        if (glm::dot(pb - pa, pc - pb) / (l0 * l1) < 0.7f) continue;  // bent more than ~45 degrees
        candidates.push_back({{a, int32_t(b), c}, {l0, l1}});
    }
    auto shares_joint = [](const Candidate& x, const Candidate& y) {
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                if (x.j[i] == y.j[k]) return true;
        return false;
    };
    auto mirrored = [](const Candidate& x, const Candidate& y) {
        for (int k = 0; k < 2; ++k)
            if (std::abs(x.bones[k] - y.bones[k]) > 0.05f * std::max(x.bones[k], y.bones[k]))
                return false;
        return true;
    };
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
        return x.bones[0] + x.bones[1] > y.bones[0] + y.bones[1];
    });
    std::vector<std::pair<Candidate, Candidate>> pairs;
    for (size_t i = 0; i < candidates.size() && pairs.size() < 2; ++i)
        for (size_t k = i + 1; k < candidates.size(); ++k) {
            const Candidate &x = candidates[i], &y = candidates[k];
            bool free = !shares_joint(x, y) && mirrored(x, y);
            for (const auto& [p, q] : pairs)
                free = free && !shares_joint(x, p) && !shares_joint(x, q) && !shares_joint(y, p) &&
                       !shares_joint(y, q);
            if (free) {
                pairs.push_back({x, y});
                break;
            }
        }
    if (pairs.size() < 2) return {};
    if (depth(sk, pairs[0].first.j[0]) < depth(sk, pairs[1].first.j[0]))
        std::swap(pairs[0], pairs[1]);
    std::vector<LimbChain> found;
    for (int p = 0; p < 2; ++p)
        for (const Candidate* c : {&pairs[p].first, &pairs[p].second})
            found.push_back(
                {p == 0 ? LimbKind::arm : LimbKind::leg,
                 Side::left,
                 {c->j[0], c->j[1], c->j[2]},
                 "skeleton topology and geometry (mirrored chain of two similar, nearly "
                 "straight bones; " +
                     std::string(p == 0 ? "farther" : "closer") +
                     " from the root than the other pair)"});
    return found;
}

glm::vec3 perpendicular(const glm::vec3& v, const glm::vec3& axis) {
    const glm::vec3 p = v - glm::dot(v, axis) * axis;
    const float len = glm::length(p);
    return len > 1e-6f ? p / len : glm::vec3(0.0f);
}

// Up from the hips to the shoulders; forward along the feet (ankle to toe) or glTF's +Z.
BodyFrame body_frame(const Skeleton& sk, const BindMesh& mesh, const std::vector<char>& is_joint,
                     const std::vector<LimbChain>& limbs) {
    glm::vec3 shoulders(0.0f), hips(0.0f), toes(0.0f);
    int arms = 0, legs = 0;
    for (const LimbChain& l : limbs) {
        if (l.kind == LimbKind::arm) shoulders += position(mesh, l.joints[0]), ++arms;
        if (l.kind == LimbKind::leg) {
            hips += position(mesh, l.joints[0]), ++legs;
            const int32_t toe = main_child(sk, is_joint, l.joints[2]);
            if (toe >= 0) toes += position(mesh, toe) - position(mesh, l.joints[2]);
        }
    }
    BodyFrame f;
    f.up = arms && legs ? glm::normalize(shoulders / float(arms) - hips / float(legs))
                        : glm::vec3(0, 1, 0);
    f.forward = perpendicular(toes, f.up);
    if (glm::length(f.forward) == 0.0f) f.forward = perpendicular(glm::vec3(0, 0, 1), f.up);
    if (glm::length(f.forward) == 0.0f) f.forward = perpendicular(glm::vec3(0, -1, 0), f.up);
    f.left = glm::cross(f.up, f.forward);
    return f;
}

}  // namespace

LimbSearch find_limbs(const Skeleton& skeleton, const BindMesh& mesh,
                      const std::vector<char>& is_joint) {
    LimbSearch search;
    search.limbs = limbs_from_names(skeleton, mesh);
    bool by_topology = false;
    if (search.limbs.size() < 4) {
        std::vector<LimbChain> topo = limbs_from_topology(skeleton, mesh, is_joint);
        if (topo.size() == 4) {
            if (!search.limbs.empty())
                search.notes.push_back("joint names gave only " +
                                       std::to_string(search.limbs.size()) +
                                       " limbs; used the skeleton's topology instead");
            search.limbs = topo;
            by_topology = true;
        }
    }
    search.body = body_frame(skeleton, mesh, is_joint, search.limbs);
    if (by_topology) {
        // Sides from geometry: the character's left is up x forward.
        glm::vec3 center(0.0f);
        for (const LimbChain& l : search.limbs) center += position(mesh, l.joints[0]) / 4.0f;
        for (LimbChain& l : search.limbs)
            l.side = glm::dot(position(mesh, l.joints[0]) - center, search.body.left) >= 0
                         ? Side::left
                         : Side::right;
    }
    std::sort(search.limbs.begin(), search.limbs.end(), [](const LimbChain& x, const LimbChain& y) {
        return std::pair(x.kind, x.side) < std::pair(y.kind, y.side);
    });
    for (LimbKind kind : {LimbKind::arm, LimbKind::leg})
        for (Side side : {Side::left, Side::right})
            if (std::none_of(search.limbs.begin(), search.limbs.end(),
                             [&](const LimbChain& l) { return l.kind == kind && l.side == side; }))
                search.notes.push_back("no " + limb_name(kind, side) +
                                       " found from joint names or skeleton topology");
    return search;
}

std::string limb_name(LimbKind kind, Side side) {
    return std::string(kind == LimbKind::arm ? "arm" : "leg") +
           (side == Side::left ? "_left" : "_right");
}

}  // namespace sweepskin::baker
