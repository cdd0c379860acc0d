// The engine loop (samples/engine_loop) for a few steps on both backends: every character's
// records in the crowd's shared vertex buffer are what deforming it alone gives (one
// CharacterJob over all its vertices, at the time it was posed), its uvs are its mesh's, and the
// executable runs and reports its frame times, or refuses a bad asset with one sentence.
#include <cmath>
#include <cstring>
#include <regex>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "engine_loop.h"
#include "gl_context.h"
#include "process.h"

namespace sweepskin::engine_loop {
namespace {

using testing::run;
using testing::shell_word;

const CrowdAsset& mannequiny() {
    static const CrowdAsset shared = [] {
        CrowdAsset a;
        std::string error;
        EXPECT_TRUE(load_crowd_asset(SWEEPSKIN_TEST_DATA "/mannequiny.glb", &a, &error)) << error;
        return a;
    }();
    return shared;
}

// Member `m` deformed alone, in the crowd's record layout (uv bytes zero).
std::vector<float> alone(const Crowd& crowd, const Crowd::Member& m) {
    const CrowdAsset& a = *crowd.assets()[m.asset];
    Character c;
    std::string error;
    EXPECT_TRUE(make_character(a.asset, a.rig, m.character.deformer, &c, &error)) << error;
    c.shape.keep_volume = m.character.shape.keep_volume;
    pose_clip(c, m.clip, m.time);
    const SweepStatePtr frame = make_sweep_state(a.asset);
    EXPECT_TRUE(update_character(c, frame.get()));
    std::vector<float> out(vertex_count(a.asset.scene) * kStride / sizeof(float), 0.0f);
    EXPECT_TRUE(deform_character(c, frame.get(),
                                 interleaved_layout(a.asset.scene, kStride, 0, kNormalOffset),
                                 out.data(), out.size() * sizeof(float)));
    return out;
}

struct Difference {
    float position = 0, normal = 0;  // largest, positions in character heights
    size_t uvs_differ = 0;           // records whose uv is not the mesh's
};

// The crowd's buffer `vertices` against each member deformed alone.
Difference compare(const Crowd& crowd, const std::vector<float>& vertices) {
    Difference d;
    constexpr size_t kFloats = kStride / sizeof(float);
    for (const Crowd::Member& m : crowd.members()) {
        const std::vector<float> expected = alone(crowd, m);
        const Scene& scene = crowd.assets()[m.asset]->asset.scene;
        const float height = crowd.assets()[m.asset]->asset.height;
        size_t v = 0;
        for (const MeshInstance& inst : scene.instances)
            for (const Primitive& p : scene.meshes[inst.mesh].primitives)
                for (size_t k = 0; k < p.positions.size(); ++k, ++v) {
                    const float* got = &vertices[(m.first_vertex + v) * kFloats];
                    const float* want = &expected[v * kFloats];
                    glm::vec3 g[2], w[2];
                    std::memcpy(g, got, sizeof(g));
                    std::memcpy(w, want, sizeof(w));
                    d.position = std::max(d.position, glm::distance(g[0], w[0]) / height);
                    d.normal = std::max(d.normal, glm::distance(g[1], w[1]));
                    const glm::vec2 uv = k < p.uvs.size() ? p.uvs[k] : glm::vec2(0.0f);
                    d.uvs_differ += std::memcmp(got + kUvOffset / sizeof(float), &uv, 8) != 0;
                }
    }
    return d;
}

// Five characters over three threads' vertex ranges, so that two straddle a range's end; near
// 3 heights sweeps the three nearest and skins the two behind them. The CPU's ranges write the
// bits one job writes.
TEST(EngineLoopThreads, EachCharacterOnTheCpuIsItselfAlone) {
    Options options;
    options.characters = 5, options.threads = 3, options.near = 3.0f;
    std::string error;
    const std::unique_ptr<Crowd> crowd = Crowd::create({&mannequiny()}, options, &error);
    ASSERT_TRUE(crowd) << error;
    for (int s = 0; s < 3; ++s) crowd->step();
    size_t swept = 0;
    for (const Crowd::Member& m : crowd->members()) {
        swept += m.character.deformer == Deformer::sweep;
        EXPECT_EQ(m.character.deformer == Deformer::sweep, m.distance < options.near);
    }
    EXPECT_EQ(swept, 3u);
    // Each at its own phase and speed of its clip, the last step 2/60 s in.
    for (const Crowd::Member& m : crowd->members()) {
        const Clip& clip = mannequiny().asset.scene.clips[size_t(m.clip)];
        EXPECT_FLOAT_EQ(m.time,
                        clip.start + std::fmod(m.phase + m.speed * 2.0f * kStep, clip.duration));
    }
    EXPECT_NE(crowd->members()[0].time, crowd->members()[1].time);
    EXPECT_NE(crowd->members()[0].speed, crowd->members()[1].speed);
    const Difference d = compare(*crowd, crowd->vertices());
    EXPECT_EQ(d.position, 0.0f);
    EXPECT_EQ(d.normal, 0.0f);
    EXPECT_EQ(d.uvs_differ, 0u);
}

// One compute deformer per character into one GL buffer at each character's offset.
TEST(EngineLoop, EachCharacterOnTheGpuIsItselfAlone) {
    SWEEPSKIN_SKIP_WITHOUT_GL();
    Options options;
    options.characters = 4, options.threads = 2, options.near = 3.0f;
    options.backend = Backend::gpu;
    std::string error;
    const std::unique_ptr<Crowd> crowd = Crowd::create({&mannequiny()}, options, &error);
    ASSERT_TRUE(crowd) << error;
    for (int s = 0; s < 3; ++s) crowd->step();
    crowd->finish();
    std::vector<float> vertices(crowd->vertices().size());
    glBindBuffer(GL_COPY_READ_BUFFER, crowd->gl_buffer());
    glGetBufferSubData(GL_COPY_READ_BUFFER, 0, GLsizeiptr(vertices.size() * sizeof(float)),
                       vertices.data());
    glBindBuffer(GL_COPY_READ_BUFFER, 0);
    const Difference d = compare(*crowd, vertices);
    EXPECT_LE(d.position, 1e-5f);
    EXPECT_LE(d.normal, 1e-4f);
    EXPECT_EQ(d.uvs_differ, 0u);
}

// The executable for three steps on each backend: its two lines of figures; a file that is no
// character is refused with one sentence naming it.
TEST(EngineLoop, ExecutableReportsFrameTimesOnBothBackends) {
    const std::string binary = shell_word(SWEEPSKIN_ENGINE_LOOP);
    std::string reason;
    std::vector<std::string> backends = {"cpu"};
    if (testing::gl_context(&reason)) backends.push_back("gpu");
    const std::regex report(
        "4 characters of mannequiny.glb: 41464 vertices, [0-9]+ swept; (cpu|gpu) backend, "
        "threads: 2, 3 steps\nframe time: min [0-9.]+ ms, median [0-9.]+ ms, p99 [0-9.]+ ms; "
        "[0-9.]+ M vertices/s\n");
    for (const std::string& backend : backends) {
        std::string log;
        ASSERT_EQ(run(binary + " --characters 4 --frames 3 --threads 2 --backend " + backend, &log),
                  0)
            << log;
        EXPECT_TRUE(std::regex_match(log, report)) << log;
    }
    const std::string bad = SWEEPSKIN_TEST_DATA "/LICENSES.md";
    std::string log;
    EXPECT_NE(run(binary + " --asset " + shell_word(bad), &log), 0);
    EXPECT_EQ(log.rfind("sweepskin-engine-loop: " + bad + ":", 0), 0u) << log;
    EXPECT_EQ(log.find('\n'), log.size() - 1) << log;
}

}  // namespace
}  // namespace sweepskin::engine_loop
