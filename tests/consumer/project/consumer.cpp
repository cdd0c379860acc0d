// An engine's first use of sweepskin, built against the installed package or the source tree
// (tests/consumer/CMakeLists.txt): loads a baked asset, deforms its bind pose and a frame of its
// clip with the sweep and with linear blend skinning on the CPU, and the same frame on the GPU
// backend where a GL 4.3 context can be made. With SWEEPSKIN_CONSUMER_ALL (the installed
// package's components) it also opens the asset's glTF source and bakes it, and with
// SWEEPSKIN_CONSUMER_C deforms the frame through the C API (consumer_c.c).
//   sweepskin_consumer ASSET.sweep [SOURCE.glb]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/gpu/context.h"
#include "sweepskin/gpu/deformer.h"
#ifdef SWEEPSKIN_CONSUMER_ALL
#include "sweepskin/baker/bake.h"
#include "sweepskin/gltf/load.h"
#endif

namespace {

using namespace sweepskin;

constexpr float kClipTime = 0.6f;  // seconds into clip 0

// Positions then normals of every vertex (planar_layout), or empty with a message on failure.
std::vector<glm::vec3> deform(const SweepAsset& asset, std::shared_ptr<const SweepRig> rig,
                              Deformer deformer, float clip_time, Character* character) {
    std::string error;
    if (!make_character(asset, std::move(rig), deformer, character, &error)) {
        std::fprintf(stderr, "make_character: %s\n", error.c_str());
        return {};
    }
    if (clip_time < 0) {
        set_bind_pose(asset.scene, character->pose);
    } else {
        pose_clip(*character, 0, clip_time);
    }
    SweepStatePtr frame = make_sweep_state(asset);
    std::vector<glm::vec3> vertices(2 * vertex_count(asset.scene));
    const std::vector<OutputPrimitive> layout = planar_layout(asset.scene);
    if (!update_character(*character, frame.get()) ||
        !deform_character(*character, frame.get(), layout, vertices.data(),
                          vertices.size() * sizeof(glm::vec3))) {
        std::fprintf(stderr, "deforming with %s failed\n", deformer_name(deformer));
        return {};
    }
    return vertices;
}

float largest_difference(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b,
                         size_t count) {
    float largest = 0;
    for (size_t i = 0; i < count; ++i) largest = std::max(largest, glm::length(a[i] - b[i]));
    return largest;
}

bool check(bool ok, const char* what, float value) {
    std::printf("%s %s: %g\n", ok ? "ok  " : "FAIL", what, double(value));
    return ok;
}

// The bind pose as the sweep draws it is the bind mesh that skinning reproduces; a frame of the
// clip moves the character, and its limbs ride the sweep, apart from skinning.
bool deforms_on_the_cpu(const SweepAsset& asset, std::vector<glm::vec3>* sweep_frame,
                        Character* character) {
    std::string error;
    const std::shared_ptr<const SweepRig> rig = make_sweep_rig(asset, &error);
    if (!rig || asset.limbs.empty()) {
        std::fprintf(stderr, "no sweep limbs: %s\n", error.c_str());
        return false;
    }
    Character lbs_character;
    const std::vector<glm::vec3> sweep_bind = deform(asset, rig, Deformer::sweep, -1, character);
    const std::vector<glm::vec3> lbs_bind =
        deform(asset, nullptr, Deformer::lbs, -1, &lbs_character);
    *sweep_frame = deform(asset, rig, Deformer::sweep, kClipTime, character);
    const std::vector<glm::vec3> lbs_frame =
        deform(asset, nullptr, Deformer::lbs, kClipTime, &lbs_character);
    if (sweep_bind.empty() || lbs_bind.empty() || sweep_frame->empty() || lbs_frame.empty())
        return false;
    const size_t n = vertex_count(asset.scene);
    float normal_error = 0;
    for (size_t i = n; i < 2 * n; ++i)
        normal_error = std::max(normal_error, std::abs(glm::length((*sweep_frame)[i]) - 1));
    bool ok = check(largest_difference(sweep_bind, lbs_bind, n) < 1e-4f * asset.height,
                    "bind pose, sweep against skinning (of the height)",
                    largest_difference(sweep_bind, lbs_bind, n) / asset.height);
    ok &= check(largest_difference(*sweep_frame, sweep_bind, n) > 0.01f * asset.height,
                "clip frame moved from the bind pose (of the height)",
                largest_difference(*sweep_frame, sweep_bind, n) / asset.height);
    ok &= check(largest_difference(*sweep_frame, lbs_frame, n) > 1e-4f * asset.height,
                "clip frame, sweep apart from skinning (of the height)",
                largest_difference(*sweep_frame, lbs_frame, n) / asset.height);
    ok &= check(normal_error < 1e-4f, "clip frame, unit normals (largest error)", normal_error);
    return ok;
}

// The same frame from the compute deformer: its shaders are compiled into the library.
bool deforms_on_the_gpu(const SweepAsset& asset, const Character& character,
                        const std::vector<glm::vec3>& cpu) {
    std::string error;
    gpu::Context context;
    if (!gpu::Context::create(&context, &error)) {
        std::printf("skip GPU frame: %s\n", error.c_str());
        return true;
    }
    gpu::ComputeDeformer deformer;
    SweepStatePtr frame = make_sweep_state(asset);
    Character posed = character;
    std::vector<glm::vec3> positions, normals;
    if (!gpu::ComputeDeformer::create(asset, *character.rig, &deformer, &error) ||
        !update_character(posed, frame.get()) || !deformer.update(posed, frame.get()) ||
        !deformer.read_back(&positions, &normals)) {
        std::fprintf(stderr, "GPU frame failed: %s\n", error.c_str());
        return false;
    }
    const size_t n = vertex_count(asset.scene);
    return check(
        positions.size() == n && largest_difference(positions, cpu, n) < 1e-5f * asset.height,
        "GPU frame against the CPU's (of the height)",
        largest_difference(positions, cpu, n) / asset.height);
}

#ifdef SWEEPSKIN_CONSUMER_ALL
// The asset's glTF source, opened by sweepskin::gltf and baked again by sweepskin::baker: the
// same vertices and limbs as the asset.
bool bakes_the_source(const char* path, const SweepAsset& baked) {
    SweepAsset source, rebaked;
    bool is_baked = true;
    std::string error;
    baker::BakeReport report;
    if (!gltf::load_character(path, &source, &is_baked, &error) || is_baked ||
        !baker::bake(source.scene, {}, &rebaked, &report, &error)) {
        std::fprintf(stderr, "%s: %s\n", path, error.c_str());
        return false;
    }
    return check(vertex_count(rebaked.scene) == vertex_count(baked.scene) &&
                     rebaked.limbs.size() == baked.limbs.size(),
                 "glTF source baked: limbs", float(rebaked.limbs.size()));
}
#endif

#ifdef SWEEPSKIN_CONSUMER_C
extern "C" float c_api_frame_difference(const char* path, float time, const float* expected,
                                        size_t count);

bool c_api_deforms_alike(const char* path, const SweepAsset& asset,
                         const std::vector<glm::vec3>& frame) {
    const float largest =
        c_api_frame_difference(path, kClipTime, &frame[0].x, vertex_count(asset.scene));
    return check(largest >= 0 && largest <= 1e-6f * asset.height,
                 "C API frame against the C++ one (of the height)", largest / asset.height);
}
#endif

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: sweepskin_consumer ASSET.sweep [SOURCE.glb]\n");
        return 2;
    }
    SweepAsset asset;
    std::string error;
    if (!load_asset(argv[1], &asset, &error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 1;
    }
    Character character;
    std::vector<glm::vec3> frame;
    bool ok = deforms_on_the_cpu(asset, &frame, &character) &&
              deforms_on_the_gpu(asset, character, frame);
#ifdef SWEEPSKIN_CONSUMER_ALL
    ok = ok && argc > 2 && bakes_the_source(argv[2], asset);
#endif
#ifdef SWEEPSKIN_CONSUMER_C
    ok = ok && c_api_deforms_alike(argv[1], asset, frame);
#endif
    return ok ? 0 : 1;
}
