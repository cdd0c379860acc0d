// SWEEPSKIN_ellipsoidal_sweep: the sweep written into a character's .glb and read back with its
// scene. The sweep is RiggedFigure.v3.sweep's, baked from RiggedFigure.glb (a stored version-3
// asset, so no baker is needed); the files that must be refused are that .glb edited here.
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gltf_builder.h"
#include "sweepskin/asset.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/gltf/sweep_extension.h"

namespace sweepskin::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

std::vector<uint8_t> read_fixture(const std::string& name) {
    std::ifstream in(std::string(SWEEPSKIN_TEST_DATA) + "/" + name, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

uint32_t u32_at(const std::vector<uint8_t>& b, size_t at) {
    uint32_t v;
    std::memcpy(&v, &b[at], 4);
    return v;
}

// A GLB's JSON and BIN chunk, and the same put back together.
struct Glb {
    json doc;
    std::vector<uint8_t> bin;
};
Glb split(const std::vector<uint8_t>& glb) {
    const uint32_t json_size = u32_at(glb, 12), bin_at = 20 + json_size;
    Glb g;
    g.doc = json::parse(glb.begin() + 20, glb.begin() + bin_at);
    g.bin.assign(glb.begin() + bin_at + 8, glb.begin() + bin_at + 8 + u32_at(glb, bin_at));
    return g;
}
std::vector<uint8_t> join(const Glb& g) {
    std::string text = g.doc.dump();
    text.resize((text.size() + 3) & ~size_t(3), ' ');
    std::vector<uint8_t> bin = g.bin;
    bin.resize((bin.size() + 3) & ~size_t(3), 0);
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2), u32(uint32_t(28 + text.size() + bin.size()));
    u32(uint32_t(text.size())), out.insert(out.end(), {'J', 'S', 'O', 'N'});
    out.insert(out.end(), text.begin(), text.end());
    u32(uint32_t(bin.size())), out.insert(out.end(), {'B', 'I', 'N', 0});
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

class SweepExtension : public ::testing::Test {
  protected:
    void SetUp() override {
        in_ = read_fixture("RiggedFigure.glb");
        std::string error;
        ASSERT_TRUE(load_asset(std::string(SWEEPSKIN_TEST_DATA) + "/RiggedFigure.v3.sweep", &sweep_,
                               &error))
            << error;
        ASSERT_FALSE(sweep_.limbs.empty());
        ASSERT_TRUE(gltf::add_sweep_extension(in_, "RiggedFigure.glb", sweep_, &out_, &error))
            << error;
    }
    // load_character_from_memory of `bytes` as "edited.glb": its error, empty when it loaded.
    std::string load_error(const std::vector<uint8_t>& bytes) {
        SweepAsset asset;
        bool baked = false;
        std::string error;
        if (gltf::load_character_from_memory(bytes, "edited.glb", &asset, &baked, &error))
            return {};
        EXPECT_TRUE(is_one_sentence_naming(error, "edited.glb"));
        return error;
    }
    // The accessor's bytes in the BIN chunk, which RiggedFigure stores tightly packed.
    uint8_t* accessor_bytes(Glb& g, int accessor) {
        const json& a = g.doc["accessors"][accessor];
        const json& view = g.doc["bufferViews"][a["bufferView"].get<int>()];
        return g.bin.data() + view.value("byteOffset", 0) + a.value("byteOffset", 0);
    }
    std::vector<uint8_t> in_, out_;
    SweepAsset sweep_;
};

TEST_F(SweepExtension, KeepsTheFileAndAddsOnlyTheExtension) {
    Glb in = split(in_), out = split(out_);
    ASSERT_EQ(out.bin.size() % 4, 0u);
    EXPECT_TRUE(std::equal(in.bin.begin(), in.bin.end(), out.bin.begin()));

    const json ext = out.doc["extensions"][gltf::kSweepExtension];
    EXPECT_EQ(ext["version"], 1);
    EXPECT_EQ(out.doc["extensionsUsed"], json::array({gltf::kSweepExtension}));
    EXPECT_FALSE(out.doc.contains("extensionsRequired"));
    const json view = out.doc["bufferViews"].back();
    EXPECT_EQ(ext["bufferView"], out.doc["bufferViews"].size() - 1);
    EXPECT_EQ(view["buffer"], 0);
    EXPECT_EQ(view["byteOffset"].get<size_t>() % 4, 0u);
    EXPECT_EQ(out.doc["buffers"][0]["byteLength"],
              view["byteOffset"].get<size_t>() + view["byteLength"].get<size_t>());
    const std::vector<uint8_t> payload = serialize_sweep(sweep_);
    EXPECT_TRUE(std::equal(payload.begin(), payload.end(),
                           out.bin.begin() + view["byteOffset"].get<std::ptrdiff_t>()));

    // Without what was added the JSON is the input's, and a plain load reads the same scene.
    out.doc.erase("extensions"), out.doc.erase("extensionsUsed");
    out.doc["bufferViews"].erase(out.doc["bufferViews"].size() - 1);
    out.doc["buffers"][0]["byteLength"] = in.doc["buffers"][0]["byteLength"];
    EXPECT_EQ(out.doc, in.doc);
    const LoadResult plain_in = load_bytes(in_), plain_out = load_bytes(out_);
    ASSERT_TRUE(plain_out.ok) << plain_out.error;
    SweepAsset a, b;
    a.scene = plain_in.scene, b.scene = plain_out.scene;
    EXPECT_EQ(serialize_asset(a), serialize_asset(b));
}

TEST_F(SweepExtension, LoadsTheSweepItCarriesWithTheScene) {
    SweepAsset loaded;
    bool baked = false;
    std::string error;
    ASSERT_TRUE(gltf::load_character_from_memory(out_, "out.glb", &loaded, &baked, &error))
        << error;
    EXPECT_TRUE(baked);
    EXPECT_EQ(serialize_sweep(loaded), serialize_sweep(sweep_));
    EXPECT_EQ(loaded.limbs.size(), sweep_.limbs.size());
    EXPECT_EQ(loaded.height, sweep_.height);
    // The same asset as the .sweep gives, scene and all.
    sweep_.scene.source = loaded.scene.source;
    EXPECT_EQ(serialize_asset(loaded), serialize_asset(sweep_));

    ASSERT_TRUE(gltf::load_character_from_memory(in_, "in.glb", &loaded, &baked, &error)) << error;
    EXPECT_FALSE(baked);
    EXPECT_TRUE(loaded.limbs.empty());
}

TEST_F(SweepExtension, AddingAgainReplacesTheSweep) {
    std::vector<uint8_t> again;
    std::string error;
    ASSERT_TRUE(gltf::add_sweep_extension(out_, "out.glb", sweep_, &again, &error)) << error;
    EXPECT_EQ(again, out_);
}

TEST_F(SweepExtension, ReorderedTrianglesAreRefusedNamingThePrimitive) {
    // What an optimizer's reordering for the vertex cache does: the same triangles, another order.
    Glb g = split(out_);
    const json& prim = g.doc["meshes"][0]["primitives"][0];
    const int indices = prim["indices"];
    ASSERT_EQ(g.doc["accessors"][indices]["componentType"], kUnsignedShort);
    const size_t count = g.doc["accessors"][indices]["count"];
    auto* tri = reinterpret_cast<uint16_t*>(accessor_bytes(g, indices));
    for (size_t t = 0; t < count / 6; ++t)
        std::swap_ranges(tri + 3 * t, tri + 3 * t + 3, tri + count - 3 * (t + 1));
    const std::string error = load_error(join(g));
    EXPECT_THAT(error, HasSubstr("mesh 0 ('Proxy') primitive 0 on node 1 has other positions or "
                                 "triangles than its SWEEPSKIN_ellipsoidal_sweep extension was "
                                 "bound to (rewritten or reordered since)"));
    // The file as it is still plays without the sweep.
    EXPECT_TRUE(load_bytes(join(g)).ok);
}

TEST_F(SweepExtension, MovedPositionsAreRefused) {
    Glb g = split(out_);
    const int positions = g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    reinterpret_cast<float*>(accessor_bytes(g, positions))[7] += 1e-3f;
    EXPECT_THAT(load_error(join(g)), HasSubstr("mesh 0 ('Proxy') primitive 0 on node 1 has other "
                                               "positions or triangles"));
}

TEST_F(SweepExtension, FewerVerticesAreRefusedWithTheCounts) {
    Glb g = split(out_);
    json& prim = g.doc["meshes"][0]["primitives"][0];
    for (auto& [name, accessor] : prim["attributes"].items())
        g.doc["accessors"][accessor.get<int>()]["count"] = 300;
    const int indices = prim["indices"];
    auto* idx = reinterpret_cast<uint16_t*>(accessor_bytes(g, indices));
    for (size_t i = 0; i < g.doc["accessors"][indices]["count"].get<size_t>(); ++i)
        idx[i] = uint16_t(idx[i] % 300);
    EXPECT_THAT(load_error(join(g)),
                HasSubstr("mesh 0 ('Proxy') primitive 0 on node 1 has 300 vertices and 768 "
                          "triangle indices where its SWEEPSKIN_ellipsoidal_sweep extension was "
                          "bound to 370 and 768"));
}

TEST_F(SweepExtension, ChangedNodesAreRefused) {
    Glb g = split(out_);
    g.doc["nodes"].push_back({{"name", "added"}});
    g.doc["scenes"][0]["nodes"].push_back(g.doc["nodes"].size() - 1);
    EXPECT_THAT(load_error(join(g)),
                HasSubstr("has 23 nodes where its SWEEPSKIN_ellipsoidal_sweep extension was "
                          "bound to 22"));
    // The same nodes, their children listed in another order: another skeleton order.
    g = split(out_);
    for (json& node : g.doc["nodes"])
        if (node.contains("children") && node["children"].size() > 1)
            std::reverse(node["children"].begin(), node["children"].end());
    EXPECT_THAT(load_error(join(g)), HasSubstr("has its 22 nodes in another order than its "
                                               "SWEEPSKIN_ellipsoidal_sweep extension was bound"));
}

TEST_F(SweepExtension, DamagedPayloadIsRefused) {
    Glb g = split(out_);
    const json& view = g.doc["bufferViews"].back();
    g.bin[view["byteOffset"].get<size_t>() + view["byteLength"].get<size_t>() - 40] ^= 0x55;
    EXPECT_THAT(load_error(join(g)),
                HasSubstr("edited.glb: its SWEEPSKIN_ellipsoidal_sweep payload has a corrupt"));
}

TEST_F(SweepExtension, MalformedExtensionsAreRefused) {
    auto with = [&](const char* key, json value) {
        Glb g = split(out_);
        g.doc["extensions"][gltf::kSweepExtension][key] = value;
        return load_error(join(g));
    };
    EXPECT_THAT(with("version", 2), HasSubstr("is version 2, which this sweepskin does not read"));
    EXPECT_THAT(with("bufferView", 999), HasSubstr("names a buffer view that does not exist"));
    EXPECT_THAT(with("bufferView", -1), HasSubstr("\"bufferView\" is missing or not a whole"));
    EXPECT_THAT(with("nodes", "all"), HasSubstr("has no \"nodes\" or \"primitives\" array"));
    EXPECT_THAT(with("primitives", json::array({{{"node", 1}}})),
                HasSubstr("has a primitive whose \"mesh\" is missing"));
    // A whole .sweep where the sweep alone belongs: the payload's header says which it is.
    Glb g = split(out_);
    const std::vector<uint8_t> whole = serialize_asset(sweep_);
    json& view = g.doc["bufferViews"].back();
    g.bin.resize(view["byteOffset"].get<size_t>());
    g.bin.insert(g.bin.end(), whole.begin(), whole.end());
    view["byteLength"] = whole.size();
    g.doc["buffers"][0]["byteLength"] = g.bin.size();
    EXPECT_THAT(load_error(join(g)), HasSubstr("is a whole .sweep asset, not the sweep alone"));
}

TEST_F(SweepExtension, PayloadIsNotAnAsset) {
    SweepAsset asset;
    std::string error;
    EXPECT_FALSE(deserialize_asset(serialize_sweep(sweep_), "payload.sweep", &asset, &error));
    EXPECT_EQ(error,
              "payload.sweep: holds the sweep alone (a glTF extension's payload), not its "
              "scene.");
}

TEST_F(SweepExtension, WriterRefusesFilesItCannotCarryTheSweepIn) {
    std::vector<uint8_t> out;
    std::string error;
    EXPECT_FALSE(gltf::add_sweep_extension(read_fixture("SimpleSkin.gltf"), "SimpleSkin.gltf",
                                           sweep_, &out, &error));
    EXPECT_EQ(error,
              "SimpleSkin.gltf: is not a .glb file, whose binary chunk would carry the "
              "sweep.");
    EXPECT_FALSE(gltf::add_sweep_extension(read_fixture("CesiumMan.glb"), "CesiumMan.glb", sweep_,
                                           &out, &error));
    EXPECT_EQ(error,
              "CesiumMan.glb: is not the file the sweep was baked from (its nodes or "
              "vertex data differ).");
    EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace sweepskin::test
