// Files the loader must refuse: unsupported required extensions, truncated or corrupt bytes,
// accessors outside their buffers, non-finite values. Each gives false and one sentence naming
// the file, never a crash (CI runs these under ASan/UBSan).
#include <cmath>
#include <cstring>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::test {
namespace {

using ::testing::HasSubstr;

// A small but complete character: skinned triangle, a joint, a clip.
GltfBuilder small_character() {
    GltfBuilder b;
    const int joint = b.add_node({{"name", "joint"}, {"translation", {0, 1, 0}}});
    const std::vector<uint8_t> joints(12, 0);
    const std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    const std::vector<uint16_t> indices = {0, 1, 2};
    const int mesh = b.add_mesh({{"POSITION", b.add_accessor(kTrianglePositions, "VEC3")},
                                 {"JOINTS_0", b.add_accessor(joints, "VEC4")},
                                 {"WEIGHTS_0", b.add_accessor(weights, "VEC4")}},
                                b.add_accessor(indices, "SCALAR"));
    b.add_node({{"mesh", mesh}, {"skin", b.add_skin({joint})}});
    b.add_channel(0, joint, "translation", b.add_accessor(std::vector<float>{0, 1}, "SCALAR"),
                  b.add_accessor(std::vector<float>{0, 0, 0, 0, 2, 0}, "VEC3"));
    return b;
}

void expect_rejected(const std::vector<uint8_t>& bytes, const std::string& name,
                     const std::string& reason = "") {
    const LoadResult r = load_bytes(bytes, name);
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(is_one_sentence_naming(r.error, name));
    if (!reason.empty()) {
        EXPECT_THAT(r.error, HasSubstr(reason));
    }
}

TEST(Errors, SmallCharacterIsValid) {
    const LoadResult r = load_bytes(small_character().glb());
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_TRUE(r.warnings.empty());
}

TEST(Errors, UnsupportedRequiredExtensionIsNamed) {
    GltfBuilder b = small_character();
    b.use_extension("KHR_meshopt_compression", true);
    expect_rejected(b.glb(), "meshopt.glb", "KHR_meshopt_compression");
    expect_rejected(b.gltf_embedded(), "meshopt.gltf", "KHR_meshopt_compression");
}

TEST(Errors, UnsupportedExtensionThatIsOnlyUsedIsFine) {
    GltfBuilder b = small_character();
    b.use_extension("KHR_meshopt_compression", false);
    const LoadResult r = load_bytes(b.glb());
    EXPECT_TRUE(r.ok) << r.error;
}

TEST(Errors, EverySupportedRequiredExtensionLoads) {
    for (const std::string& ext : gltf::supported_required_extensions()) {
        GltfBuilder b = small_character();
        b.use_extension(ext, true);
        const LoadResult r = load_bytes(b.glb());
        EXPECT_TRUE(r.ok) << ext << ": " << r.error;
    }
}

TEST(Errors, GlbCutInHalf) {
    std::vector<uint8_t> bytes = small_character().glb();
    bytes.resize(bytes.size() / 2);
    expect_rejected(bytes, "half.glb");
}

TEST(Errors, EveryTruncationOfAGlbIsRejected) {
    const std::vector<uint8_t> whole = small_character().glb();
    for (size_t size = 0; size < whole.size(); ++size) {
        SCOPED_TRACE(size);
        expect_rejected(std::vector<uint8_t>(whole.begin(), whole.begin() + size), "cut.glb");
    }
}

TEST(Errors, EveryTruncationOfAGltfIsRejected) {
    const std::vector<uint8_t> whole = small_character().gltf_embedded();
    for (size_t size = 0; size < whole.size(); size += 7) {
        SCOPED_TRACE(size);
        expect_rejected(std::vector<uint8_t>(whole.begin(), whole.begin() + size), "cut.gltf");
    }
}

// Deterministic noise (a 32-bit LCG), optionally behind a plausible GLB header.
std::vector<uint8_t> noise(size_t size, uint32_t seed) {
    std::vector<uint8_t> bytes(size);
    for (uint8_t& byte : bytes) {
        seed = seed * 1664525u + 1013904223u;
        byte = static_cast<uint8_t>(seed >> 24);
    }
    return bytes;
}

TEST(Errors, GarbageBytesAreRejected) {
    for (const size_t size : {1, 3, 4, 19, 20, 64, 1000}) {
        SCOPED_TRACE(size);
        expect_rejected(noise(size, uint32_t(size)), "garbage.bin");
        std::vector<uint8_t> with_magic = noise(size + 20, uint32_t(size) + 7);
        std::memcpy(with_magic.data(), "glTF", 4);
        expect_rejected(with_magic, "garbage.glb");
    }
}

TEST(Errors, EmptyFileIsRejected) {
    expect_rejected({}, "empty.glb", "empty");
}

TEST(Errors, NotJsonIsRejected) {
    const std::string text = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [";
    expect_rejected({text.begin(), text.end()}, "broken.gltf");
}

// Every single corrupted byte either still loads or is refused cleanly; nothing crashes.
TEST(Errors, CorruptedBytesNeverCrash) {
    const std::vector<uint8_t> whole = small_character().glb();
    for (size_t at = 0; at < whole.size(); ++at) {
        for (const uint8_t value : {uint8_t(0x00), uint8_t(0xff), uint8_t(whole[at] ^ 0x01)}) {
            std::vector<uint8_t> bytes = whole;
            bytes[at] = value;
            const LoadResult r = load_bytes(bytes, "corrupt.glb");
            if (!r.ok) {
                EXPECT_TRUE(is_one_sentence_naming(r.error, "corrupt.glb")) << "byte " << at;
            }
        }
    }
}

TEST(Errors, AccessorReadingPastItsBuffer) {
    GltfBuilder b = small_character();
    b.doc()["accessors"][0]["count"] = 4;  // the view holds three positions
    expect_rejected(b.glb(), "overrun.glb", "past the end");
}

TEST(Errors, AccessorOffsetPastItsView) {
    GltfBuilder b = small_character();
    b.doc()["accessors"][0]["byteOffset"] = 4;
    expect_rejected(b.glb(), "offset.glb", "past the end");
}

TEST(Errors, BufferViewPastItsBuffer) {
    GltfBuilder b = small_character();
    b.doc()["bufferViews"][0]["byteOffset"] = 1u << 20;
    expect_rejected(b.glb(), "view.glb");
}

// Counts whose byte sizes wrap around 64 bits, or that no memory could hold, are refused before
// anything is allocated or read.
TEST(Errors, AccessorCountsBeyondTheBufferAreRejected) {
    const std::vector<uint64_t> counts = {uint64_t(1) << 62, (uint64_t(1) << 62) + 1,
                                          uint64_t(1) << 40, uint64_t(1) << 32,
                                          std::numeric_limits<uint64_t>::max()};
    // POSITION (VEC3 float), JOINTS_0 (VEC4 u8), WEIGHTS_0 (VEC4 float), indices (u16).
    for (const int accessor : {0, 1, 2, 3})
        for (const uint64_t count : counts) {
            SCOPED_TRACE(testing::Message() << "accessor " << accessor << " count " << count);
            GltfBuilder b = small_character();
            b.doc()["accessors"][accessor]["count"] = count;
            expect_rejected(b.glb(), "count.glb");
        }
}

TEST(Errors, HugeSparseAccessorWithoutDataIsRejected) {
    GltfBuilder b = small_character();
    const int positions =
        b.add_sparse_accessor(std::vector<float>{}, 3, "VEC3", {1}, {1.0f, 2.0f, 3.0f});
    b.doc()["accessors"][positions]["count"] = uint64_t(1) << 40;
    b.doc()["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = positions;
    expect_rejected(b.glb(), "sparse.glb");
}

TEST(Errors, NanInPositions) {
    GltfBuilder b;
    std::vector<float> positions = kTrianglePositions;
    positions[4] = std::numeric_limits<float>::quiet_NaN();
    b.add_node({{"mesh", b.add_mesh({{"POSITION", b.add_accessor(positions, "VEC3")}})}});
    expect_rejected(b.glb(), "nan.glb", "NaN");
}

TEST(Errors, InfinityInAClip) {
    GltfBuilder b = small_character();
    const float inf = std::numeric_limits<float>::infinity();
    b.add_channel(0, 0, "scale", b.add_accessor(std::vector<float>{0}, "SCALAR"),
                  b.add_accessor(std::vector<float>{1, inf, 1}, "VEC3"));
    expect_rejected(b.glb(), "inf.glb");
}

// The BIN chunk header claims more bytes than follow it (a file cut inside its last chunk but
// with a patched total length).
TEST(Errors, BinChunkLongerThanTheFile) {
    std::vector<uint8_t> bytes = small_character().glb();
    uint32_t json_length = 0;
    std::memcpy(&json_length, &bytes[12], 4);
    const size_t bin_header = 20 + json_length;
    uint32_t bin_length = 0;
    std::memcpy(&bin_length, &bytes[bin_header], 4);
    bin_length += 8;
    std::memcpy(&bytes[bin_header], &bin_length, 4);
    expect_rejected(bytes, "chunk.glb");
}

TEST(Errors, MissingAccessorIsRejected) {
    GltfBuilder b = small_character();
    b.doc()["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
    expect_rejected(b.glb(), "accessor.glb");
}

TEST(Errors, MissingMeshOrSkinIsRejected) {
    GltfBuilder missing_mesh = small_character();
    missing_mesh.doc()["nodes"][1]["mesh"] = 5;
    expect_rejected(missing_mesh.glb(), "mesh.glb");
    GltfBuilder missing_skin = small_character();
    missing_skin.doc()["nodes"][1]["skin"] = 5;
    expect_rejected(missing_skin.glb(), "skin.glb");
}

TEST(Errors, ShortExternalBufferIsRejected) {
    const GltfBuilder b = small_character();
    const auto dir = fresh_temp_dir();
    const auto path = b.write_gltf_with_bin(dir, "short");
    std::vector<uint8_t> half(b.binary().begin(), b.binary().begin() + b.binary().size() / 2);
    write_bytes(dir / "short.bin", half);
    const LoadResult r = load_path(path);
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(is_one_sentence_naming(r.error, path.string()));
}

TEST(Errors, FailedLoadLeavesTheSceneAlone) {
    Scene scene;
    scene.source = "previous";
    std::string error;
    std::vector<uint8_t> bytes = small_character().glb();
    bytes.resize(40);
    EXPECT_FALSE(gltf::load_from_memory(bytes, "cut.glb", ".", &scene, &error));
    EXPECT_EQ(scene.source, "previous");
}

}  // namespace
}  // namespace sweepskin::test
