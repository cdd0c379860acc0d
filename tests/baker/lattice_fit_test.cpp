// The lattices sized to the data: the least-squares fit (baker/src/lattice_fit.cpp) on a limb
// with a bump of known shape, the 16-bit quantization of every level, and the fit's lattices as
// the asset stores them and the runtime draws them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mba.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

// The synthetic humanoid with a smooth bump of known shape on its left arm: a Gaussian in angle
// and along the arm, 40 % of the arm's radius high, on the forearm's front.
Scene character_with_bump() {
    Scene scene = testing::make_character();
    const glm::vec3 axis_point(0.0f, 1.5f, 0.0f);  // the left arm runs along +x at this height
    for (glm::vec3& p : scene.meshes[0].primitives[0].positions) {
        if (p.x < 0.2f || std::abs(p.y - axis_point.y) > 0.1f || std::abs(p.z) > 0.1f) continue;
        const glm::vec2 radial(p.y - axis_point.y, p.z);
        const float angle = std::atan2(radial.y, radial.x), along = p.x - 0.46f;
        const float lift = 0.4f * std::exp(-(angle * angle) / 0.3f - along * along / 0.004f);
        p.y += lift * radial.x, p.z += lift * radial.y;
    }
    return scene;
}

// Every vertex at the bind pose as the runtime draws `asset` with `rig` (the sweep, its detail
// as set) or without (the skinning, which is the source).
std::vector<glm::vec3> drawn(const SweepAsset& asset, const std::shared_ptr<SweepRig>& rig) {
    Character character;
    std::string error;
    EXPECT_TRUE(
        make_character(asset, rig, rig ? Deformer::sweep : Deformer::lbs, &character, &error))
        << error;
    set_bind_pose(asset.scene, character.pose);
    const SweepStatePtr frame = make_sweep_state(asset);
    update_character(character, frame.get());
    std::vector<glm::vec3> out(vertex_count(asset.scene));
    deform_character(character, frame.get(),
                     interleaved_layout(asset.scene, sizeof(glm::vec3), 0, kNoAttribute),
                     out.data(), out.size() * sizeof(glm::vec3));
    return out;
}

struct Errors {
    double rms = 0, max = 0;  // of each limb vertex from the source, absolute
};

// Each limb's lattice-only rest-pose error, measured here, on the asset as loaded from its bytes.
std::vector<Errors> lattice_only_errors(const SweepAsset& baked) {
    SweepAsset asset;
    std::string error;
    EXPECT_TRUE(deserialize_asset(serialize_asset(baked), "x.sweep", &asset, &error)) << error;
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    EXPECT_TRUE(rig) << error;
    const std::vector<glm::vec3> source = drawn(asset, nullptr), sweep = drawn(asset, rig);
    std::vector<Errors> out;
    for (const Limb& limb : asset.limbs) {
        Errors e;
        for (const LimbVertex& v : limb.vertices) {
            const double d = glm::distance(sweep[v.vertex], source[v.vertex]);
            e.rms += d * d, e.max = std::max(e.max, d);
        }
        e.rms = std::sqrt(e.rms / double(limb.vertices.size()));
        out.push_back(e);
    }
    return out;
}

baker::BakeReport bake_lattice_only(const Scene& scene, baker::LatticeFit fit, uint32_t levels,
                                    SweepAsset* asset) {
    baker::BakeOptions options;
    options.residuals = false;
    options.lattice_fit = fit;
    options.levels = levels;
    baker::BakeReport report;
    std::string error;
    EXPECT_TRUE(baker::bake(scene, options, asset, &report, &error)) << error;
    return report;
}

// The bytes the levels of a limb's lattices take as stored: 16-bit codes and a 16-byte header.
double level_bytes(const Limb& limb) {
    double bytes = 0;
    for (const DisplacementLayer& layer : limb.layers)
        for (const Lattice& level : layer.levels) bytes += 16 + 2 * double(level.control.size());
    return bytes;
}

// The default fit carries the bump within the bar in at most 4 bytes per limb vertex, and its
// error is the one the bake reports, measured again on the asset as loaded.
TEST(LatticeFit, CarriesAKnownBumpWithinItsReportedError) {
    const Scene scene = character_with_bump();
    SweepAsset asset;
    const baker::BakeReport report = bake_lattice_only(scene, {}, 0, &asset);
    EXPECT_STREQ(baker::lattice_fit_name(report.lattice_fit), "least_squares");
    ASSERT_EQ(asset.limbs.size(), 4u);
    const std::vector<Errors> measured = lattice_only_errors(asset);
    for (size_t l = 0; l < asset.limbs.size(); ++l) {
        const baker::LimbReport& r = report.limbs[l];
        ASSERT_EQ(r.name, asset.limbs[l].name);
        EXPECT_NEAR(measured[l].rms, r.lattice_only.rms, 1e-6 * r.length) << r.name;
        EXPECT_NEAR(measured[l].max, r.lattice_only.max, 1e-6 * r.length) << r.name;
        EXPECT_LE(r.lattice_only.rms / r.length, 0.002) << r.name;
        EXPECT_LE(r.lattice_only.max / r.length, 0.01) << r.name;
        EXPECT_LE(level_bytes(asset.limbs[l]) / double(asset.limbs[l].vertices.size()), 4.0)
            << r.name;
    }
    // The bump is there to carry: the base sweep alone misses it by far more than the bar.
    SweepAsset flat;
    std::string error;
    ASSERT_TRUE(deserialize_asset(serialize_asset(asset), "x.sweep", &flat, &error)) << error;
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(flat, &error);
    ASSERT_TRUE(rig) << error;
    const float none[] = {0.0f};
    ASSERT_TRUE(set_detail(flat, *rig, 0, Span<const float>(none, 1), 0.0f, &error)) << error;
    const std::vector<glm::vec3> source = drawn(flat, nullptr), base = drawn(flat, rig);
    double worst = 0;
    for (const LimbVertex& v : flat.limbs[0].vertices)
        worst = std::max(worst, double(glm::distance(base[v.vertex], source[v.vertex])));
    EXPECT_GT(worst / report.limbs[0].length, 0.02);
}

// Every level is stored in 16 bits: each value a whole multiple of the level's step, the step
// max |value| / 32767, so no value moved by more than step / 2 = max |value| / 65534; quantizing
// again moves nothing.
TEST(LatticeFit, QuantizationIsBoundedByTheScale) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> value(-0.03f, 0.02f);
    Lattice lattice;
    lattice.columns = 8, lattice.cells = 5;
    lattice.control.resize(lattice.rows() * lattice.columns);
    for (float& c : lattice.control) c = value(rng);
    float scale = 0;
    for (float c : lattice.control) scale = std::max(scale, std::abs(c));
    const Lattice q = quantize(lattice);
    EXPECT_FLOAT_EQ(q.step, scale / 32767.0f);
    for (size_t i = 0; i < q.control.size(); ++i) {
        EXPECT_LE(std::abs(q.control[i] - lattice.control[i]), scale / 65534.0f * 1.0001f);
        const float code = std::round(q.control[i] / q.step);
        EXPECT_LE(std::abs(code), 32767.0f);
        EXPECT_EQ(code * q.step, q.control[i]);
    }
    EXPECT_EQ(quantize(q).control, q.control);
    EXPECT_EQ(quantize(q).step, q.step);

    // The baker's levels, from either fit, are quantized so.
    baker::LatticeSamples samples;
    for (int i = 0; i < 400; ++i) {
        const float u = float(i % 20) / 20.0f, v = float(i / 20) / 19.0f;
        samples.u.push_back(u), samples.v.push_back(v);
        samples.value.push_back(0.01f * std::sin(6.2831853f * u) * v);
    }
    for (const baker::LatticeFit fit : {baker::LatticeFit::least_squares, baker::LatticeFit::mba}) {
        baker::MbaLimits limits;
        limits.fit = fit;
        limits.max_levels = 3;
        for (const Lattice& level : baker::fit_multilevel(samples, 4, 4, limits).levels) {
            EXPECT_GT(level.step, 0.0f);
            EXPECT_EQ(quantize(level).control, level.control);
        }
    }
}

// The stage is not bypassed: the lattices the fit makes are what the asset stores and the runtime
// draws. With the same levels, least squares and MBA give different lattice-only errors, each
// the one its bake reports, measured on the asset as loaded; least squares the smaller.
TEST(LatticeFit, TheAssetDrawsTheFitsLattices) {
    const Scene scene = character_with_bump();
    SweepAsset fitted, averaged;
    const baker::BakeReport ls = bake_lattice_only(scene, baker::LatticeFit::least_squares, 2,
                                                   &fitted),
                            mba = bake_lattice_only(scene, baker::LatticeFit::mba, 2, &averaged);
    const std::vector<Errors> ls_measured = lattice_only_errors(fitted),
                              mba_measured = lattice_only_errors(averaged);
    for (size_t l = 0; l < 4; ++l) {
        const double length = ls.limbs[l].length;
        EXPECT_NEAR(ls_measured[l].max, ls.limbs[l].lattice_only.max, 1e-6 * length);
        EXPECT_NEAR(mba_measured[l].max, mba.limbs[l].lattice_only.max, 1e-6 * length);
        EXPECT_NEAR(ls_measured[l].rms, ls.limbs[l].lattice_only.rms, 1e-6 * length);
        EXPECT_NEAR(mba_measured[l].rms, mba.limbs[l].lattice_only.rms, 1e-6 * length);
        EXPECT_LT(ls.limbs[l].lattice_only.rms, 0.7 * mba.limbs[l].lattice_only.rms)
            << ls.limbs[l].name;
    }
    EXPECT_NE(fitted.metadata.find("\"lattice_fit\":\"least_squares\""), std::string::npos);
    EXPECT_NE(averaged.metadata.find("\"lattice_fit\":\"mba\""), std::string::npos);
}

}  // namespace
}  // namespace sweepskin
