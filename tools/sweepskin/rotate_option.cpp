#include "rotate_option.h"

#include <cmath>
#include <cstdio>

#include <glm/gtc/quaternion.hpp>

#include "commands.h"

namespace sweepskin::cli {

JointRotation parse_rotation(const Scene& scene, const std::string& spec) {
    const size_t eq = spec.rfind('=');
    float x, y, z, deg;
    char tail;
    if (eq == std::string::npos ||
        std::sscanf(spec.c_str() + eq + 1, "%f,%f,%f,%f%c", &x, &y, &z, &deg, &tail) != 4)
        throw CommandError("--rotate '" + spec + "' is not of the form JOINT=x,y,z,DEGREES.");
    const std::string joint = spec.substr(0, eq);
    const int32_t node = scene.skeleton.find(joint);
    if (node < 0) throw CommandError(scene.source + ": has no joint named '" + joint + "'.");
    const glm::vec3 axis(x, y, z);
    if (!(glm::length(axis) > 0.0f) || !std::isfinite(deg))
        throw CommandError("--rotate '" + spec + "' needs a non-zero axis and a finite angle.");
    return {node, glm::angleAxis(glm::radians(deg), glm::normalize(axis))};
}

void apply_rotation(const JointRotation& rotation, ScenePose& pose) {
    Transform& local = pose.locals[size_t(rotation.node)];
    local.rotation = glm::normalize(local.rotation * rotation.rotation);
}

void apply_rotation(const Scene& scene, const std::string& spec, ScenePose& pose) {
    apply_rotation(parse_rotation(scene, spec), pose);
}

}  // namespace sweepskin::cli
