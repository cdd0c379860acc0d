#include "rotate_option.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "commands.h"

namespace sweepskin::cli {
namespace {

// `what` names the rotation in messages (the --rotate spec or the pose file's entry).
void rotate_joint(const Scene& scene, const std::string& joint, const glm::vec3& axis, float deg,
                  const std::string& what, ScenePose& pose) {
    const int32_t node = scene.skeleton.find(joint);
    if (node < 0) throw CommandError(scene.source + ": has no joint named '" + joint + "'.");
    if (!(glm::length(axis) > 0.0f) || !std::isfinite(glm::length(axis)) || !std::isfinite(deg))
        throw CommandError(what + " needs a non-zero axis and a finite angle.");
    Transform& local = pose.locals[node];
    local.rotation =
        glm::normalize(local.rotation * glm::angleAxis(glm::radians(deg), glm::normalize(axis)));
}

}  // namespace

void apply_rotation(const Scene& scene, const std::string& spec, ScenePose& pose) {
    const size_t eq = spec.rfind('=');
    float x, y, z, deg;
    char tail;
    if (eq == std::string::npos ||
        std::sscanf(spec.c_str() + eq + 1, "%f,%f,%f,%f%c", &x, &y, &z, &deg, &tail) != 4)
        throw CommandError("--rotate '" + spec + "' is not of the form JOINT=x,y,z,DEGREES.");
    rotate_joint(scene, spec.substr(0, eq), {x, y, z}, deg, "--rotate '" + spec + "'", pose);
}

void apply_pose_file(const Scene& scene, const std::string& path, ScenePose& pose) {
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
    for (size_t i = 0; i < j["rotations"].size(); ++i) {
        const nlohmann::json& r = j["rotations"][i];
        const std::string what = path + ": rotation " + std::to_string(i);
        if (!r.is_object() || !r.contains("joint") || !r["joint"].is_string() ||
            !r.contains("axis") || !r["axis"].is_array() || r["axis"].size() != 3 ||
            !r.contains("degrees") || !r["degrees"].is_number())
            throw CommandError(what +
                               " is not {\"joint\": NAME, \"axis\": [x, y, z], "
                               "\"degrees\": D}.");
        glm::vec3 axis;
        for (int k = 0; k < 3; ++k) {
            if (!r["axis"][k].is_number()) throw CommandError(what + " has a non-numeric axis.");
            axis[k] = r["axis"][k].get<float>();
        }
        rotate_joint(scene, r["joint"].get<std::string>(), axis, r["degrees"].get<float>(), what,
                     pose);
    }
}

}  // namespace sweepskin::cli
