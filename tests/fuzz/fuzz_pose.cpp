// The pose file of `sweepskin pose --pose-file` (tools/sweepskin/rotate_option.cpp) on a small
// skeleton: every input gives rotations of its joints, or a CommandError of one sentence naming
// the file; no other exception escapes, and every rotation is a finite unit quaternion.
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "commands.h"
#include "fuzz_target.h"
#include "rotate_option.h"

using namespace sweepskin;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const Scene scene = [] {
        Scene s;
        s.source = "skeleton.glb";
        s.skeleton.parents = {-1, 0, 1};
        s.skeleton.names = {"hips", "elbow_left", "wrist_left"};
        s.skeleton.rest.resize(3);
        s.source_nodes = {0, 1, 2};
        return s;
    }();
    const std::string path = fuzz::write_input(data, size, ".json");
    try {
        for (const cli::JointRotation& r : cli::read_pose_file(scene, path)) {
            SWEEPSKIN_FUZZ_CHECK(r.node >= 0 && size_t(r.node) < scene.skeleton.size(),
                                 "rotations name a joint");
            const glm::quat& q = r.rotation;
            SWEEPSKIN_FUZZ_CHECK(std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) &&
                                     std::isfinite(q.z) && std::abs(glm::length(q) - 1.0f) < 1e-3f,
                                 "rotations are finite unit quaternions");
        }
    } catch (const cli::CommandError& e) {
        SWEEPSKIN_FUZZ_CHECK(fuzz::one_sentence(e.what(), path), "the error names the file");
    }
    std::remove(path.c_str());
    return 0;
}
