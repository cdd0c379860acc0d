// Paper §4.1: the joints of each limb from geometric criteria along it — the limb's samples
// are cut into cross-sections along its axis; the wrist and ankle are where the hand or foot
// begins (the section narrows, or the foot reaches forward), the shoulder and hip sit inside
// the limb's root, the elbow and knee between them and the wrist or ankle at the proportions of
// a human limb, moved to the narrowest section nearby. detect_rig runs the whole of §4.1.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "feature_points.h"
#include "sweepskin/baker/scan.h"

namespace sweepskin::baker {
namespace {

constexpr int kBins = 80;

struct Section {
    glm::vec3 center{0.0f};  // middle of the section's extents
    float a = 0, b = 0;      // extents along e1 and e2
    size_t count = 0;
    float width() const { return std::max(a, b); }
};

float percentile(std::vector<float>& v, float q) {
    const size_t k = std::min(v.size() - 1, size_t(q * float(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

// Sections of `points` in kBins slabs along `dir` from `origin` over `length`, of the points
// within `reach` of the axis.
std::vector<Section> profile(const std::vector<glm::vec3>& points, const glm::vec3& origin,
                             const glm::vec3& dir, const glm::vec3& e1, const glm::vec3& e2,
                             float length, float reach) {
    std::vector<std::vector<float>> a(kBins), b(kBins);
    for (const glm::vec3& p : points) {
        const float along = glm::dot(p - origin, dir) / length;
        if (along < 0 || along >= 1 || glm::length(p - origin - along * length * dir) > reach)
            continue;
        const int k = int(along * kBins);
        a[k].push_back(glm::dot(p - origin, e1));
        b[k].push_back(glm::dot(p - origin, e2));
    }
    std::vector<Section> out(kBins);
    for (int k = 0; k < kBins; ++k) {
        out[k].count = a[k].size();
        const float mid = (float(k) + 0.5f) / kBins * length;
        if (a[k].size() < 4) {
            out[k].center = origin + mid * dir;
            continue;
        }
        const float a0 = percentile(a[k], 0.02f), a1 = percentile(a[k], 0.98f);
        const float b0 = percentile(b[k], 0.02f), b1 = percentile(b[k], 0.98f);
        out[k].a = a1 - a0, out[k].b = b1 - b0;
        out[k].center = origin + mid * dir + 0.5f * (a0 + a1) * e1 + 0.5f * (b0 + b1) * e2;
    }
    // Empty slabs take their neighbours' sections, moved along the axis by a slab.
    for (int k = 1; k < kBins; ++k)
        if (out[k].count < 4 && out[k - 1].count >= 4) {
            out[k] = out[k - 1], out[k].count = 0;
            out[k].center += length / kBins * dir;
        }
    return out;
}

// The bin of the narrowest section (widest extent, smoothed over three bins) in [lo, hi).
int narrowest(const std::vector<Section>& s, float lo, float hi) {
    int best = int(lo * kBins);
    float best_area = INFINITY;
    for (int k = std::max(1, int(lo * kBins)); k < std::min(kBins - 1, int(hi * kBins)); ++k) {
        const float area = s[k - 1].width() + s[k].width() + s[k + 1].width();
        if (area < best_area) best_area = area, best = k;
    }
    return best;
}

float bin_t(int k) {
    return (float(k) + 0.5f) / kBins;
}

struct Chain {
    glm::vec3 root, middle, end, tip;  // body coordinates; tip: the hand or toe end
};

// Arm (paper Fig. 2): from the middle of the armpit-shoulder cut out to the farthest sample.
Chain arm_chain(const std::vector<glm::vec3>& pts, const FeaturePoints& fp, int side) {
    const glm::vec3 root = 0.5f * (fp.armpit[side] + fp.shoulder[side]);
    glm::vec3 tip = root;
    for (const glm::vec3& p : pts)
        if (glm::distance(p, root) > glm::distance(tip, root)) tip = p;
    const float length = glm::distance(tip, root);
    const glm::vec3 dir = (tip - root) / length;
    glm::vec3 e1 = glm::vec3(0, 1, 0) - dir.y * dir;
    e1 = glm::normalize(e1);
    const glm::vec3 e2 = glm::cross(dir, e1);
    // An arm is far thinner than long: what lies farther from its axis is torso or hip.
    const std::vector<Section> s = profile(pts, root, dir, e1, e2, length, 0.2f * length);
    // Shoulder: the middle of the cut; wrist: the narrowest section between forearm and hand;
    // elbow: halfway between them, moved to the narrowest section nearby.
    const int kw = narrowest(s, 0.45f, 0.85f);
    const float te = 0.5f * bin_t(kw);
    const int ke = narrowest(s, te - 0.03f, te + 0.03f);
    return {root, s[ke].center, s[kw].center, tip};
}

// Leg: straight down from the crotch; where the geometry is silent, statistical criteria (paper
// §4.1). The ankle is halfway up the foot (the lowest sections, much deeper front to back than the
// shin). The hip lies over the thigh, 13 % of the way from the crotch up to the armpits: a human's
// hip joints sit about 3.5 % of the height above the crotch, which lies about 27 % of it below the
// armpits (quaternius' skeleton: 0.12). Sideways it follows the thigh's tilt (legs turned inwards
// until the thighs touch, or spread) up to that height; front to back it is the thigh's middle. The
// knee is 46 % of the way from hip to ankle (human proportions).
constexpr float kHipPerTorso = 0.13f;
constexpr float kKneePerLeg = 0.46f;

Chain leg_chain(const std::vector<glm::vec3>& pts, const FeaturePoints& fp,
                const BodySamples& body) {
    const glm::vec3 root = fp.crotch;
    const float length = fp.crotch.y - body.min.y;
    const std::vector<Section> s = profile(pts, root, glm::vec3(0, -1, 0), glm::vec3(1, 0, 0),
                                           glm::vec3(0, 0, 1), length, INFINITY);
    std::vector<float> depth;
    for (int k = int(0.55f * kBins); k < int(0.8f * kBins); ++k) depth.push_back(s[k].b);
    const float shin = percentile(depth, 0.5f);
    int top = kBins - 1;  // the foot's highest section
    for (int k = int(0.8f * kBins); k < kBins; ++k)
        if (s[k].b > 1.3f * shin) {
            top = k;
            break;
        }
    // The thigh, below the crotch down to about the knee: its sections' mean center and the
    // least-squares slope of their x against height, over the slabs holding points.
    glm::vec3 mean(0.0f);
    int used = 0;
    const int k0 = int(0.05f * kBins), k1 = int(0.4f * kBins);
    for (int k = k0; k < k1; ++k)
        if (s[k].count >= 4) mean += s[k].center, ++used;
    mean /= float(std::max(used, 1));
    float tilt = 0, spread = 0;
    for (int k = k0; k < k1; ++k)
        if (s[k].count >= 4) {
            const glm::vec3 d = s[k].center - mean;
            tilt += d.y * d.x, spread += d.y * d.y;
        }
    tilt /= std::max(spread, 1e-30f);
    const float armpits = 0.5f * (fp.armpit[0].y + fp.armpit[1].y);
    const float hip_y = fp.crotch.y + kHipPerTorso * (armpits - fp.crotch.y);
    const glm::vec3 hip(mean.x + tilt * (hip_y - mean.y), hip_y, mean.z);
    const glm::vec3 shin_center = s[std::max(0, top - 2)].center;
    const float foot_top = s[top].center.y;
    const glm::vec3 ankle(shin_center.x, 0.5f * (body.min.y + foot_top), shin_center.z);
    const float knee_y = hip.y + kKneePerLeg * (ankle.y - hip.y);
    const Section& knee_section =
        s[std::min(kBins - 1, int((fp.crotch.y - knee_y) / length * kBins))];
    glm::vec3 toe = ankle;
    for (const glm::vec3& p : pts)
        if (p.y < foot_top && p.z > toe.z) toe.z = p.z;
    return {hip, glm::vec3(knee_section.center.x, knee_y, knee_section.center.z), ankle, toe};
}

// The rules behind each joint (README "Detection"), by chain position.
const char* const kArmRules[4] = {"armpit_shoulder_cut", "narrowest_near_halfway",
                                  "narrowest_forearm_hand", "farthest_arm_point"};
const char* const kLegRules[4] = {"thigh_axis_torso_proportion", "hip_ankle_proportion",
                                  "halfway_up_foot", "front_of_foot"};

// Thigh against shin (hip to knee, knee to ankle): a human's are about equal (Drillis and
// Contini: 0.245 and 0.246 of the height; 46 % puts the knee at 0.85). Outside 0.6-1.6 a joint
// given in the rig file (or found on a body unlike a human's) is out of place, said as where the
// knee would keep the proportion.
void check_leg(const Rig& rig, const std::string& side, float height,
               std::vector<RigDisagreement>* out) {
    const RigJoint *hip = rig.joint("hip" + side), *knee = rig.joint("knee" + side),
                   *ankle = rig.joint("ankle" + side);
    const float thigh = glm::distance(hip->position, knee->position),
                shin = glm::distance(knee->position, ankle->position);
    if (thigh >= 0.6f * shin && thigh <= 1.6f * shin) return;
    const glm::vec3 expected = hip->position + kKneePerLeg * (ankle->position - hip->position);
    char why[96];
    std::snprintf(why, sizeof why, "hip-knee : knee-ankle is %.2f, outside a human's 0.6-1.6",
                  double(thigh / std::max(shin, 1e-30f)));
    out->push_back({knee->name, knee->rule, "hip_knee_ankle_ratio", expected,
                    glm::distance(knee->position, expected) / height, why});
}

}  // namespace

bool detect_rig(const ScanGeometry& scan, const Rig& given, Rig* rig,
                std::vector<std::string>* notes, std::string* error) {
    const std::vector<glm::vec3> samples = surface_samples(scan);
    const BodyAxes axes = find_axes(samples, given.up ? &*given.up : nullptr, notes);
    const BodySamples body = to_body(samples, axes);
    if (!(body.height > 0)) {
        *error = scan.source + ": the scan is flat or a single point (no height).";
        return false;
    }
    FeaturePoints fp;
    std::string why;
    if (!find_feature_points(body, given, axes, &fp, &why)) {
        *error = scan.source + ": " + why + ".";
        return false;
    }
    Rig out;
    out.units = given.units;
    out.up = axes.up;
    auto add_point = [&](const char* name, const glm::vec3& body_p, const std::string& rule) {
        out.feature_points.push_back({name, axes.to_scan(body_p)});
        out.feature_rules.push_back({name, given.feature(name) ? "given" : rule});
    };
    add_point("crotch", fp.crotch, fp.crotch_rule);
    add_point("armpit_left", fp.armpit[0], "torso_widens");
    add_point("armpit_right", fp.armpit[1], "torso_widens");
    add_point("shoulder_left", fp.shoulder[0], "top_above_armpit");
    add_point("shoulder_right", fp.shoulder[1], "top_above_armpit");
    for (RigDisagreement d : fp.disagreements) {
        d.other_position = axes.to_scan(d.other_position);
        out.disagreements.push_back(d);
    }
    // Joints: detected, then any given joint replaces its detected position.
    const char* names[2][4] = {{"shoulder", "elbow", "wrist", "fingertip"},
                               {"hip", "knee", "ankle", "toe"}};
    Chain chains[2][2];
    for (int limb = 0; limb < 2; ++limb)
        for (int side = 0; side < 2; ++side) {
            const std::vector<glm::vec3> pts = limb_samples(body, fp, limb == 0, side);
            if (pts.size() < 32) {
                *error = scan.source + ": no " + (side == 0 ? "left " : "right ") +
                         (limb == 0 ? "arm" : "leg") + " found beyond the " +
                         (limb == 0 ? "armpit" : "crotch") + " (too few points there).";
                return false;
            }
            chains[limb][side] = limb == 0 ? arm_chain(pts, fp, side) : leg_chain(pts, fp, body);
        }
    auto add = [&](const std::string& name, const std::string& parent, const glm::vec3& body_p,
                   const char* rule) {
        const RigJoint* g = given.joint(name);
        out.joints.push_back(
            {name, parent, g ? g->position : axes.to_scan(body_p), g ? "given" : rule});
    };
    // Trunk: pelvis between the hips, chest between the shoulders, neck at the shoulder points'
    // height, head top the highest sample above the pelvis.
    const glm::vec3 hips = 0.5f * (chains[1][0].root + chains[1][1].root);
    const glm::vec3 shoulders = 0.5f * (chains[0][0].root + chains[0][1].root);
    glm::vec3 top = shoulders;
    for (const glm::vec3& p : body.points)
        if (std::abs(p.x - hips.x) < 0.05f * body.height && p.y > top.y) top = p;
    const float neck_y = 0.5f * (fp.shoulder[0].y + fp.shoulder[1].y);
    add("pelvis", "", hips, "between_hips");
    add("chest", "pelvis", glm::vec3(shoulders.x, 0.5f * (shoulders.y + hips.y), shoulders.z),
        "between_hips_and_shoulders");
    add("neck", "chest", glm::vec3(shoulders.x, neck_y, shoulders.z), "shoulder_points_height");
    add("head", "neck", glm::vec3(shoulders.x, neck_y + 0.4f * (top.y - neck_y), shoulders.z),
        "neck_to_top_proportion");
    add("head_top", "head", glm::vec3(shoulders.x, top.y, shoulders.z), "highest_point");
    for (int limb = 0; limb < 2; ++limb)
        for (int side = 0; side < 2; ++side) {
            const std::string suffix = side == 0 ? "_left" : "_right";
            const Chain& c = chains[limb][side];
            const char* const* rules = limb == 0 ? kArmRules : kLegRules;
            add(names[limb][0] + suffix, limb == 0 ? "chest" : "pelvis", c.root, rules[0]);
            add(names[limb][1] + suffix, names[limb][0] + suffix, c.middle, rules[1]);
            add(names[limb][2] + suffix, names[limb][1] + suffix, c.end, rules[2]);
            add(names[limb][3] + suffix, names[limb][2] + suffix, c.tip, rules[3]);
        }
    // Joints the rig file adds beyond these keep their place.
    for (const RigJoint& j : given.joints)
        if (!out.joint(j.name)) {
            out.joints.push_back(j);
            out.joints.back().rule = "given";
        }
    for (const char* side : {"_left", "_right"})
        check_leg(out, side, body.height, &out.disagreements);
    *rig = std::move(out);
    return true;
}

}  // namespace sweepskin::baker
