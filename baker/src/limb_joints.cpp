// Paper §4.1: the joints of each limb from geometric criteria along it — the limb's samples
// are cut into cross-sections along its axis; the wrist and ankle are where the hand or foot
// begins (the section narrows, or the foot reaches forward), the shoulder and hip sit inside
// the limb's root, the elbow and knee between them and the wrist or ankle at the proportions of
// a human limb, moved to the narrowest section nearby. detect_rig runs the whole of §4.1.
#include <algorithm>
#include <cmath>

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
    // Empty slabs take their neighbours' sections.
    for (int k = 1; k < kBins; ++k)
        if (out[k].count < 4 && out[k - 1].count >= 4) {
            const glm::vec3 c = out[k].center;
            out[k] = out[k - 1], out[k].center = c, out[k].count = 0;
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

// Leg: straight down from the crotch. The ankle is halfway up the foot (the lowest sections,
// much deeper front to back than the shin), the hip 5.5 % of the height above the crotch over
// the upper thigh, the knee 46 % of the way from hip to ankle (human proportions).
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
    glm::vec3 axis(0.0f);  // mean section center of the upper thigh
    for (int k = int(0.05f * kBins); k < int(0.3f * kBins); ++k) axis += s[k].center;
    axis /= float(int(0.3f * kBins) - int(0.05f * kBins));
    const glm::vec3 shin_center = s[std::max(0, top - 2)].center;
    const float foot_top = s[top].center.y;
    const glm::vec3 ankle(shin_center.x, 0.5f * (body.min.y + foot_top), shin_center.z);
    const glm::vec3 hip(axis.x, fp.crotch.y + 0.055f * body.height, axis.z);
    const float knee_y = hip.y + 0.46f * (ankle.y - hip.y);
    const Section& knee_section =
        s[std::min(kBins - 1, int((fp.crotch.y - knee_y) / length * kBins))];
    glm::vec3 toe = ankle;
    for (const glm::vec3& p : pts)
        if (p.y < foot_top && p.z > toe.z) toe.z = p.z;
    return {hip, glm::vec3(knee_section.center.x, knee_y, knee_section.center.z), ankle, toe};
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
    out.feature_points = {{"crotch", axes.to_scan(fp.crotch)},
                          {"armpit_left", axes.to_scan(fp.armpit[0])},
                          {"armpit_right", axes.to_scan(fp.armpit[1])},
                          {"shoulder_left", axes.to_scan(fp.shoulder[0])},
                          {"shoulder_right", axes.to_scan(fp.shoulder[1])}};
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
    auto add = [&](const std::string& name, const std::string& parent, const glm::vec3& body_p) {
        const RigJoint* g = given.joint(name);
        out.joints.push_back({name, parent, g ? g->position : axes.to_scan(body_p)});
    };
    // Trunk: pelvis between the hips, chest between the shoulders, neck at the shoulder points'
    // height, head top the highest sample above the pelvis.
    const glm::vec3 hips = 0.5f * (chains[1][0].root + chains[1][1].root);
    const glm::vec3 shoulders = 0.5f * (chains[0][0].root + chains[0][1].root);
    glm::vec3 top = shoulders;
    for (const glm::vec3& p : body.points)
        if (std::abs(p.x - hips.x) < 0.05f * body.height && p.y > top.y) top = p;
    const float neck_y = 0.5f * (fp.shoulder[0].y + fp.shoulder[1].y);
    add("pelvis", "", hips);
    add("chest", "pelvis", glm::vec3(shoulders.x, 0.5f * (shoulders.y + hips.y), shoulders.z));
    add("neck", "chest", glm::vec3(shoulders.x, neck_y, shoulders.z));
    add("head", "neck", glm::vec3(shoulders.x, neck_y + 0.4f * (top.y - neck_y), shoulders.z));
    add("head_top", "head", glm::vec3(shoulders.x, top.y, shoulders.z));
    for (int limb = 0; limb < 2; ++limb)
        for (int side = 0; side < 2; ++side) {
            const std::string suffix = side == 0 ? "_left" : "_right";
            const Chain& c = chains[limb][side];
            add(names[limb][0] + suffix, limb == 0 ? "chest" : "pelvis", c.root);
            add(names[limb][1] + suffix, names[limb][0] + suffix, c.middle);
            add(names[limb][2] + suffix, names[limb][1] + suffix, c.end);
            add(names[limb][3] + suffix, names[limb][2] + suffix, c.tip);
        }
    // Joints the rig file adds beyond these keep their place.
    for (const RigJoint& j : given.joints)
        if (!out.joint(j.name)) out.joints.push_back(j);
    *rig = std::move(out);
    return true;
}

}  // namespace sweepskin::baker
