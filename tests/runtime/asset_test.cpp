// The .sweep container: round trip, determinism, and clear failures on damaged files.
#include "sweepskin/asset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "sweepskin/lattice_evaluator.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin {
namespace {

SweepAsset make_asset() {
    SweepAsset a;
    Scene& s = a.scene;
    s.skeleton.parents = {-1, 0, 1};
    s.skeleton.names = {"root", "elbow", "wrist"};
    s.skeleton.rest.resize(3);
    s.source_nodes = {0, 1, 2};
    Primitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    p.normals.assign(3, glm::vec3(0, 0, 1));
    p.indices = {0, 1, 2};
    p.influences = 4;
    p.joints.assign(12, 0);
    p.weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    p.tangents = {{1, 0, 0, 1}, {1, 0, 0, -1}, {0, 1, 0, 1}};
    p.targets = {{{}, {}, {{0, 0.5f, 0}, {0, 0, 0}, {0.5f, 0, 0}}}};
    s.meshes = {{"m", {p}, {0.0f}}};
    s.rest_weights = {0.0f};
    s.skins = {{"skin", {0, 1, 2}, {glm::mat4(1), glm::mat4(2), glm::mat4(0.5f)}}};
    s.skins[0].inverse_binds[1][3] = glm::vec4(-1, 0.25f, 3, 1);
    s.instances = {{0, 0, 0, 0, 1}};
    Channel ch;
    ch.node = 1;
    ch.times = {0, 1};
    ch.values = {0, 0, 0, 1, 1, 1};
    s.clips = {{"clip", 0, 1, {ch}}};
    Limb l;
    l.name = "arm_left";
    l.joints[0] = 0, l.joints[1] = 1, l.joints[2] = 2;
    l.rest_length[0] = l.rest_length[1] = 1;
    l.hinge_offset = 0.2f;
    l.s_begin = 0, l.s_end = 2;
    const CubicSpline one = make_natural_spline({0, 2}, {0.1f, 0.1f});
    l.profile = {one, one, one, one};
    l.keys = {{0.5f, 0, 0, 0.1f, 0.1f, 0.2f}};
    l.twist_profile = {0, 0.6f, 1};
    l.twist_reach = 0.25f;
    DisplacementLayer layer;
    layer.s_begin = 0, layer.s_end = 2;
    layer.v_table = {0, 0.7f, 1};
    layer.lattice.columns = 4, layer.lattice.cells = 1;
    layer.lattice.control.assign(16, 0.01f);
    layer.levels = {layer.lattice};
    l.layers = {layer};
    l.vertices = {{1, 0, 0.5f, 0.2f, 0.25f, 0.001f}};
    a.limbs = {l};
    a.height = 2;
    a.metadata = "{\"x\":1}";
    return a;
}

TEST(Asset, RoundTripsAndIsDeterministic) {
    const SweepAsset a = make_asset();
    const std::vector<uint8_t> bytes = serialize_asset(a);
    EXPECT_EQ(bytes, serialize_asset(a));
    EXPECT_EQ(bytes.size() % 16, 0u);
    SweepAsset b;
    std::string error;
    ASSERT_TRUE(deserialize_asset(bytes, "x.sweep", &b, &error)) << error;
    EXPECT_EQ(serialize_asset(b), bytes);
    // Field by field against the asset as built, not only through the writer again.
    EXPECT_EQ(b.scene.skeleton.parents, a.scene.skeleton.parents);
    EXPECT_EQ(b.scene.skeleton.names, a.scene.skeleton.names);
    EXPECT_EQ(b.scene.source_nodes, a.scene.source_nodes);
    const Primitive &pa = a.scene.meshes[0].primitives[0], &pb = b.scene.meshes[0].primitives[0];
    EXPECT_EQ(pb.positions, pa.positions);
    EXPECT_EQ(pb.normals, pa.normals);
    EXPECT_EQ(pb.tangents, pa.tangents);
    EXPECT_EQ(pb.targets[0].tangents, pa.targets[0].tangents);
    EXPECT_EQ(pb.indices, pa.indices);
    EXPECT_EQ(pb.influences, pa.influences);
    EXPECT_EQ(pb.joints, pa.joints);
    EXPECT_EQ(pb.weights, pa.weights);
    EXPECT_EQ(b.scene.skins[0].joints, a.scene.skins[0].joints);
    EXPECT_EQ(b.scene.skins[0].inverse_binds, a.scene.skins[0].inverse_binds);
    EXPECT_EQ(b.scene.instances.size(), 1u);
    EXPECT_EQ(b.scene.clips[0].name, "clip");
    EXPECT_EQ(b.scene.clips[0].channels[0].node, 1);
    EXPECT_EQ(b.scene.clips[0].channels[0].times, a.scene.clips[0].channels[0].times);
    const Limb &la = a.limbs[0], &lb = b.limbs[0];
    EXPECT_EQ(lb.name, "arm_left");
    for (int j = 0; j < 3; ++j) EXPECT_EQ(lb.joints[j], la.joints[j]);
    EXPECT_EQ(lb.rest_length[0], la.rest_length[0]);
    EXPECT_EQ(lb.hinge_offset, 0.2f);
    EXPECT_EQ(lb.s_end, 2.0f);
    for (const float at : {0.0f, 0.7f, 2.0f})
        EXPECT_EQ(lb.profile.semi_x(at), la.profile.semi_x(at));
    ASSERT_EQ(lb.keys.size(), 1u);
    EXPECT_EQ(lb.keys[0].half_length, 0.2f);
    ASSERT_EQ(lb.vertices.size(), 1u);
    EXPECT_EQ(lb.vertices[0].vertex, 1u);
    EXPECT_EQ(lb.vertices[0].s, 0.5f);
    EXPECT_EQ(lb.vertices[0].u, 0.25f);
    EXPECT_EQ(lb.vertices[0].residual, 0.001f);
    EXPECT_EQ(lb.layers[0].lattice.control, la.layers[0].lattice.control);
    EXPECT_EQ(lb.layers[0].levels.size(), 1u);
    EXPECT_EQ(b.height, 2.0f);
    EXPECT_EQ(b.limbs[0].layers[0].v_table, a.limbs[0].layers[0].v_table);
    EXPECT_EQ(b.limbs[0].twist_profile, a.limbs[0].twist_profile);
    EXPECT_EQ(b.limbs[0].twist_reach, 0.25f);
    EXPECT_EQ(b.scene.clips[0].channels[0].values, a.scene.clips[0].channels[0].values);
    EXPECT_EQ(b.metadata, a.metadata);
    for (const auto& [tag, size] : asset_section_sizes(bytes)) EXPECT_EQ(tag.size(), 4u);
}

std::string load_error(const std::vector<uint8_t>& bytes) {
    SweepAsset out;
    std::string error;
    EXPECT_FALSE(deserialize_asset(bytes, "bad.sweep", &out, &error));
    EXPECT_EQ(error.rfind("bad.sweep: ", 0), 0u) << error;
    return error;
}

TEST(Asset, RejectsDamagedFiles) {
    const std::vector<uint8_t> good = serialize_asset(make_asset());
    EXPECT_NE(load_error({}).find("magic"), std::string::npos);
    std::vector<uint8_t> bytes(good.begin(), good.begin() + long(good.size() / 2));
    EXPECT_NE(load_error(bytes).find("truncated"), std::string::npos);
    bytes = good;
    bytes[8] = 99;  // version
    EXPECT_NE(load_error(bytes).find("was made by a newer sweepskin (format version 99"),
              std::string::npos);
    bytes[8] = 2;
    EXPECT_NE(load_error(bytes).find("format version 2, older than this build reads"),
              std::string::npos);
    bytes = good;
    bytes[bytes.size() - 40] ^= 0x5a;  // inside the last section
    EXPECT_NE(load_error(bytes).find("CRC"), std::string::npos);
    // Every single-byte truncation fails cleanly, never reads past the end.
    for (size_t n = 0; n < good.size(); n += 7)
        load_error(std::vector<uint8_t>(good.begin(), good.begin() + long(n)));
}

// Sections deflate where that pays (a mesh repeats much), and a table entry whose inflated size
// is damage (beyond deflate's ratio, or not what the bytes inflate to) is refused before or while
// inflating, with the CRC of the stored bytes still valid.
TEST(Asset, DeflatesSectionsAndRefusesFalseSizes) {
    SweepAsset a = make_asset();
    Primitive& p = a.scene.meshes[0].primitives[0];
    for (int i = 0; i < 200; ++i) p.positions.push_back(glm::vec3(float(i % 7)));
    p.normals.assign(p.positions.size(), glm::vec3(0, 0, 1));
    p.tangents.assign(p.positions.size(), glm::vec4(1, 0, 0, 1));
    p.joints.assign(4 * p.positions.size(), 0);
    p.weights.assign(4 * p.positions.size(), 0.25f);
    p.targets.clear();
    a.scene.meshes[0].default_weights.clear();
    a.scene.rest_weights.clear();
    a.scene.instances[0].weights_count = 0;
    const std::vector<uint8_t> bytes = serialize_asset(a);
    // The MESH entry (the second): stored size below its inflated size.
    const auto entry = [](std::vector<uint8_t>& b, size_t field) { return &b[32 + 32 + field]; };
    std::vector<uint8_t> copy = bytes;
    uint64_t stored, inflated;
    std::memcpy(&stored, entry(copy, 16), 8), std::memcpy(&inflated, entry(copy, 24), 8);
    ASSERT_EQ(std::string(reinterpret_cast<const char*>(entry(copy, 0)), 4), "MESH");
    EXPECT_GT(inflated, 2 * stored);
    SweepAsset b;
    std::string error;
    ASSERT_TRUE(deserialize_asset(bytes, "x.sweep", &b, &error)) << error;
    EXPECT_EQ(b.scene.meshes[0].primitives[0].positions, p.positions);
    const uint64_t bomb = 2000 * stored, off_by_one = inflated + 1;
    std::memcpy(entry(copy, 24), &bomb, 8);
    EXPECT_NE(load_error(copy).find("claims to inflate past what deflate can"), std::string::npos);
    std::memcpy(entry(copy, 24), &off_by_one, 8);
    EXPECT_NE(load_error(copy).find("does not inflate to its size"), std::string::npos);
    // A version 4 file never deflated a section.
    copy = bytes;
    copy[8] = 4;
    EXPECT_NE(load_error(copy).find("did not write"), std::string::npos);
}

// An asset written by format version 3 (before tangents), stored as written then: it loads, its
// mesh is the glTF's it was baked from, it has no tangents, and it deforms as a sweep.
TEST(Asset, LoadsTheOldestVersionItReads) {
    const std::string dir = SWEEPSKIN_TEST_DATA;
    SweepAsset old;
    std::string error;
    ASSERT_TRUE(load_asset(dir + "/RiggedFigure.v3.sweep", &old, &error)) << error;
    EXPECT_EQ(old.limbs.size(), 4u);
    size_t vertices = 0;
    for (const Mesh& m : old.scene.meshes)
        for (const Primitive& p : m.primitives) {
            EXPECT_TRUE(p.tangents.empty());
            vertices += p.positions.size();
        }
    EXPECT_EQ(vertices, 370u);
    EXPECT_TRUE(make_sweep_rig(old, &error)) << error;
    // Written again, it is the current version and reads back the same.
    const std::vector<uint8_t> bytes = serialize_asset(old);
    uint32_t version;
    std::memcpy(&version, &bytes[8], 4);
    EXPECT_EQ(version, kAssetVersion);
    SweepAsset again;
    ASSERT_TRUE(deserialize_asset(bytes, "again.sweep", &again, &error)) << error;
    EXPECT_EQ(serialize_asset(again), bytes);
}

// Damage that keeps the CRCs valid: write a bad value, then re-serialize through the writer.
TEST(Asset, RejectsInconsistentContent) {
    SweepAsset a = make_asset();
    a.limbs[0].vertices[0].vertex = 99;
    EXPECT_NE(load_error(serialize_asset(a)).find("binds a vertex"), std::string::npos);
    a = make_asset();
    a.limbs[0].keys[0].semi_x = std::nanf("");
    EXPECT_NE(load_error(serialize_asset(a)).find("NaN"), std::string::npos);
    a = make_asset();
    a.scene.skeleton.parents[1] = 2;
    EXPECT_NE(load_error(serialize_asset(a)).find("SKEL"), std::string::npos);
    a = make_asset();
    a.limbs[0].rest_length[1] = 0;
    EXPECT_NE(load_error(serialize_asset(a)).find("zero-length"), std::string::npos);
    a = make_asset();
    a.scene.meshes[0].primitives[0].indices[1] = 7;
    EXPECT_NE(load_error(serialize_asset(a)).find("index"), std::string::npos);
    a = make_asset();
    a.limbs[0].twist_profile = {0, 0.7f, 0.5f, 1};
    EXPECT_NE(load_error(serialize_asset(a)).find("twist profile"), std::string::npos);
    a = make_asset();
    a.limbs[0].twist_reach = 1.5f;  // past the upper bone's 1
    EXPECT_NE(load_error(serialize_asset(a)).find("reaches past its upper bone"),
              std::string::npos);
}

// From format 6 a layer's levels are stored in 16 bits when each is a whole multiple of its step
// (quantize, as the baker leaves them), and the collapsed lattice is rebuilt as their sum: the
// levels read back bit for bit, steps and all, the collapsed lattice is scale_detail's, and the
// section is smaller than with the same levels as floats. Levels that do not each double the
// one before are refused.
TEST(Asset, RoundTripsQuantizedLattices) {
    SweepAsset a = make_asset();
    DisplacementLayer& layer = a.limbs[0].layers[0];
    Lattice coarse = layer.lattice;
    for (size_t i = 0; i < coarse.control.size(); ++i)
        coarse.control[i] = 0.01f * std::sin(float(i) * 1.3f);
    Lattice fine = refine(coarse);
    for (size_t i = 0; i < fine.control.size(); ++i)
        fine.control[i] = 0.002f * std::cos(float(i) * 0.7f);
    layer.levels = {quantize(coarse), quantize(fine)};
    layer.lattice = scale_detail(layer.levels, {});
    const std::vector<uint8_t> bytes = serialize_asset(a);
    SweepAsset b;
    std::string error;
    ASSERT_TRUE(deserialize_asset(bytes, "q.sweep", &b, &error)) << error;
    const DisplacementLayer& read = b.limbs[0].layers[0];
    ASSERT_EQ(read.levels.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(read.levels[k].control, layer.levels[k].control);
        EXPECT_EQ(read.levels[k].step, layer.levels[k].step);
        EXPECT_GT(read.levels[k].step, 0.0f);
    }
    EXPECT_EQ(read.lattice.control, layer.lattice.control);
    EXPECT_EQ(read.lattice.columns, 8u);
    EXPECT_EQ(serialize_asset(b), bytes);

    SweepAsset floats = a;
    for (Lattice& level : floats.limbs[0].layers[0].levels) level.step = 0.0f;
    const auto latt = [](const std::vector<uint8_t>& file) {
        for (const auto& [tag, size] : asset_section_sizes(file))
            if (tag == "LATT") return size;
        return size_t(0);
    };
    EXPECT_LT(latt(bytes), latt(serialize_asset(floats)));

    a.limbs[0].layers[0].levels = {quantize(coarse), quantize(coarse)};
    EXPECT_NE(load_error(serialize_asset(a)).find("do not each double the one before"),
              std::string::npos);
}

}  // namespace
}  // namespace sweepskin
