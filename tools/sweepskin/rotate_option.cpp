#include "rotate_option.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "numbers.h"

namespace sweepskin::cli {
namespace {

// A joint by name, or an unnamed one by "#index" as `sweepskin inspect` lists it; -1 if none.
int32_t find_joint(const Skeleton& skeleton, const std::string& joint) {
    const int32_t named = skeleton.find(joint);
    if (named >= 0 || joint.size() < 2 || joint[0] != '#') return named;
    char* end = nullptr;
    const long index = std::strtol(joint.c_str() + 1, &end, 10);
    return *end == '\0' && index >= 0 && size_t(index) < skeleton.size() ? int32_t(index) : -1;
}

// The rotation of `joint` by `deg` about `axis` of its frame; `what` names it in messages (the
// --rotate spec or the pose file's entry).
JointRotation joint_rotation(const Scene& scene, const std::string& joint, const glm::vec3& axis,
                             float deg, const std::string& what) {
    const int32_t node = find_joint(scene.skeleton, joint);
    if (node < 0)
        throw CommandError(what + ": " + scene.source + " has no joint named '" + joint + "'.");
    if (!(glm::length(axis) > 0.0f) || !std::isfinite(glm::length(axis)) ||
        !(std::fabs(deg) <= kMaxDegrees))
        throw CommandError(what + " needs a non-zero axis and an angle " +
                           range_text(-kMaxDegrees, kMaxDegrees) + " degrees.");
    return {node, glm::angleAxis(glm::radians(deg), glm::normalize(axis))};
}

}  // namespace

LimbMotionSpec parse_limb_motion(const SweepAsset& asset, const std::string& spec,
                                 LimbMotion motion) {
    const size_t eq = spec.rfind('=');
    const char* option = motion == LimbMotion::bend   ? "--bend"
                         : motion == LimbMotion::flex ? "--flex"
                                                      : "--twist";
    // --flex gives the angle between the bones; the others turn a joint by an angle.
    const double min = motion == LimbMotion::flex ? 0.0 : -kMaxDegrees,
                 max = motion == LimbMotion::flex ? 180.0 : kMaxDegrees;
    double deg;
    if (eq == std::string::npos || !parse_number(spec.substr(eq + 1), min, max, &deg))
        throw CommandError(std::string(option) + " '" + spec +
                           "' is not of the form LIMB=DEGREES with an angle " +
                           (motion == LimbMotion::flex ? "between the bones " : "") +
                           range_text(min, max) + " degrees.");
    const std::string name = spec.substr(0, eq);
    std::string names;
    for (size_t l = 0; l < asset.limbs.size(); ++l) {
        if (asset.limbs[l].name == name) return {l, motion, float(deg)};
        names += (names.empty() ? "" : ", ") + asset.limbs[l].name;
    }
    throw CommandError(asset.scene.source + ": has no limb named '" + name + "' (" +
                       (names.empty() ? "no limbs: bake it first" : "limbs: " + names) + ").");
}

void apply_limb_motion(const SweepAsset& asset, const LimbMotionSpec& motion, ScenePose& pose) {
    if (apply_limb_motion(asset, motion.limb, motion.motion, motion.degrees, pose)) return;
    char angle[32];
    std::snprintf(angle, sizeof angle, "%g", double(motion.degrees));
    throw CommandError("--flex '" + asset.limbs[motion.limb].name + "=" + angle +
                       "': bending the middle joint does not bring its bones to that angle.");
}

void apply_limb_motion(const SweepAsset& asset, const std::string& spec, LimbMotion motion,
                       ScenePose& pose) {
    apply_limb_motion(asset, parse_limb_motion(asset, spec, motion), pose);
}

JointRotation parse_rotation(const Scene& scene, const std::string& spec) {
    const size_t eq = spec.rfind('=');
    const std::vector<std::string> items =
        split(eq == std::string::npos ? "" : spec.substr(eq + 1), ',');
    double v[4];
    bool parsed = eq != std::string::npos && items.size() == 4;
    for (size_t k = 0; parsed && k < 4; ++k)
        parsed = parse_number(items[k], -kMaxFloat, kMaxFloat, &v[k]);
    if (!parsed)
        throw CommandError("--rotate '" + spec + "' is not of the form JOINT=x,y,z,DEGREES.");
    return joint_rotation(scene, spec.substr(0, eq), glm::vec3(v[0], v[1], v[2]), float(v[3]),
                          "--rotate '" + spec + "'");
}

void apply_rotation(const JointRotation& rotation, ScenePose& pose) {
    Transform& local = pose.locals[size_t(rotation.node)];
    local.rotation = glm::normalize(local.rotation * rotation.rotation);
}

void apply_rotation(const Scene& scene, const std::string& spec, ScenePose& pose) {
    apply_rotation(parse_rotation(scene, spec), pose);
}

std::vector<JointRotation> read_pose_file(const Scene& scene, const std::string& path) {
    std::ifstream in(path);
    if (!in) throw CommandError(path + ": cannot be opened.");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw CommandError(path + ": is not valid JSON (" + e.what() + ").");
    }
    if (!j.is_object() || !j.contains("rotations") || !j["rotations"].is_array())
        throw CommandError(path + ": has no \"rotations\" array.");
    std::vector<JointRotation> rotations;
    for (size_t i = 0; i < j["rotations"].size(); ++i) {
        const nlohmann::json& r = j["rotations"][i];
        const std::string what = path + ": rotation " + std::to_string(i);
        if (!r.is_object() || !r.contains("joint") || !r["joint"].is_string() ||
            !r.contains("axis") || !r["axis"].is_array() || r["axis"].size() != 3 ||
            !r.contains("degrees") || !r["degrees"].is_number())
            throw CommandError(what +
                               " is not {\"joint\": NAME, \"axis\": [x, y, z], \"degrees\": D}.");
        // Doubles first, held to float's range (a float cannot hold every number JSON writes):
        // joint_rotation then refuses what is out of its own.
        const auto as_float = [](const nlohmann::json& v) {
            const double most = std::numeric_limits<float>::max();
            return float(std::clamp(v.get<double>(), -most, most));
        };
        glm::vec3 axis;
        for (int k = 0; k < 3; ++k) {
            if (!r["axis"][k].is_number()) throw CommandError(what + " has a non-numeric axis.");
            axis[k] = as_float(r["axis"][k]);
        }
        rotations.push_back(joint_rotation(scene, r["joint"].get<std::string>(), axis,
                                           as_float(r["degrees"]), what));
    }
    return rotations;
}

}  // namespace sweepskin::cli
