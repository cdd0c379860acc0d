// Compressed copies of the fixtures, made at test time by the CTest fixture compress_fixtures
// (tests/reference/compress_fixtures.mjs: gltf-pipeline's Draco, gltfpack's meshopt), pose and
// bake as their originals do. Neither tool keeps the vertices as they were: Draco rebuilds them
// from its connectivity (dropping unreferenced ones, merging or splitting others) and gltfpack
// welds those that quantization makes equal, in both cases in a new order. So each compressed
// vertex is compared with the original vertex nearest to it at the stored pose, there and posed.
// Every case prints its counts and worst errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sweepskin::testing::shell_word;
using sweepskin::testing::sweepskin;

struct Point {
    double x, y, z;
};

double distance(const Point& a, const Point& b) {
    return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                     (a.z - b.z) * (a.z - b.z));
}

double diagonal(const std::vector<Point>& points) {
    Point lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Point& p : points) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    return distance(lo, hi);
}

// Points of a set near a given one, by a sweep along x over the points sorted by x.
class PointSet {
  public:
    explicit PointSet(const std::vector<Point>& points) : points_(points), order_(points.size()) {
        std::iota(order_.begin(), order_.end(), size_t(0));
        std::sort(order_.begin(), order_.end(),
                  [&](size_t a, size_t b) { return points_[a].x < points_[b].x; });
    }

    // Calls visit(i) for every point i within `radius` of q.
    template <typename Visit>
    void near(const Point& q, double radius, Visit visit) const {
        const auto start = std::lower_bound(order_.begin(), order_.end(), q.x - radius,
                                            [&](size_t i, double x) { return points_[i].x < x; });
        for (auto it = start; it != order_.end() && points_[*it].x <= q.x + radius; ++it)
            if (distance(points_[*it], q) <= radius) visit(*it);
    }

    size_t nearest(const Point& q) const {
        size_t best = 0;
        for (double radius = 1e-6;; radius *= 4) {
            double best_distance = INFINITY;
            near(q, radius, [&](size_t i) {
                const double d = distance(points_[i], q);
                if (d < best_distance) best = i, best_distance = d;
            });
            if (best_distance <= radius) return best;
        }
    }

  private:
    const std::vector<Point>& points_;
    std::vector<size_t> order_;
};

struct Posed {
    std::vector<Point> positions, normals;
};

struct Case {
    std::string fixture;    // in SWEEPSKIN_TEST_DATA
    std::string pose_args;  // `sweepskin pose` options of the posed comparison
};

struct Codec {
    std::string name;  // the compressed copy is NAME.<name>.glb (.gltf for a .gltf)
    // Largest distance from a compressed vertex to its original, in bounding-box diagonals, at the
    // stored pose and posed. At rest it is the quantization of positions: half a step of 11 bits
    // (Draco) or 14 bits (gltfpack) of each primitive's or mesh's extent along each axis, 4.2e-4
    // or 5.3e-5 of it; a whole step (1.1e-4) where gltfpack welds vertices that quantization made
    // equal; plus, where the stored pose is not the bind pose, the 8-bit skin weights. Posed, the
    // weights and, for gltfpack, the animations (rotations 12 bits, translations and scales 16,
    // resampled at 30 Hz) add theirs. Measured over the cases below: Draco 4.2e-4 at rest and
    // posed, gltfpack 1.2e-4 at rest and 6.4e-4 posed; the bounds leave some room above that.
    double rest_bound;
    double posed_bound;
};

const Codec kDraco{"draco", 5e-4, 1e-3};
const Codec kMeshopt{"meshopt", 2.5e-4, 1.5e-3};

fs::path compressed_copy(const std::string& fixture, const Codec& codec) {
    const fs::path original(fixture);
    const std::string ext = codec.name == "draco" ? ".glb" : original.extension().string();
    return fs::path(SWEEPSKIN_COMPRESSED_DATA) /
           (original.stem().string() + "." + codec.name + ext);
}

class Compressed : public sweepskin::testing::TempDirTest,
                   public ::testing::WithParamInterface<std::tuple<Case, Codec>> {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        const auto& [c, codec] = GetParam();
        original_ = fs::path(SWEEPSKIN_TEST_DATA) / c.fixture;
        compressed_ = compressed_copy(c.fixture, codec);
        ASSERT_TRUE(fs::exists(compressed_))
            << compressed_ << " is made by the CTest fixture compress_fixtures";
    }

    // World-space positions and normals of every primitive that `sweepskin pose` writes, in its
    // order.
    Posed posed(const fs::path& file, const std::string& options) {
        const fs::path out = dir_ / "posed.json";
        std::string log;
        EXPECT_EQ(sweepskin("pose " + shell_word(file.string()) + " " + options + " --out " +
                                shell_word(out.string()),
                            &log),
                  0)
            << log;
        Posed result;
        std::ifstream in(out);
        if (!in) return result;
        const json doc = json::parse(in);
        for (const json& mesh : doc.at("meshes")) {
            for (const char* key : {"positions", "normals"}) {
                const std::vector<double> p = mesh.at(key).get<std::vector<double>>();
                std::vector<Point>& points = key[0] == 'p' ? result.positions : result.normals;
                for (size_t i = 0; i + 2 < p.size(); i += 3)
                    points.push_back({p[i], p[i + 1], p[i + 2]});
            }
        }
        return result;
    }

    fs::path original_, compressed_;
};

// The original vertex a compressed one came from: among those within `radius` of it at the stored
// pose the one of the nearest normal, since pieces that meet (mannequiny's segments, hard edges)
// put vertices of different joints and normals at one place. The posed positions, which are what
// is measured, play no part.
size_t original_of(const PointSet& original, const Posed& rest, const Posed& rest_copy, size_t i,
                   double radius) {
    size_t best = original.nearest(rest_copy.positions[i]);
    double best_normal = INFINITY;
    original.near(rest_copy.positions[i], radius, [&](size_t o) {
        const double d = distance(rest.normals[o], rest_copy.normals[i]);
        if (d < best_normal) best = o, best_normal = d;
    });
    return best;
}

TEST_P(Compressed, PosesAsTheOriginalWithinQuantization) {
    const auto& [c, codec] = GetParam();
    const Posed rest = posed(original_, ""), rest_copy = posed(compressed_, "");
    const Posed pose = posed(original_, c.pose_args), pose_copy = posed(compressed_, c.pose_args);
    ASSERT_FALSE(rest.positions.empty());
    ASSERT_EQ(rest_copy.positions.size(), pose_copy.positions.size());
    ASSERT_EQ(rest.positions.size(), pose.positions.size());
    const double size = diagonal(rest.positions), radius = codec.rest_bound * size;

    const PointSet original(rest.positions), copy(rest_copy.positions);
    double worst_rest = 0, worst_pose = 0;
    for (size_t i = 0; i < rest_copy.positions.size(); ++i) {
        const size_t o = original_of(original, rest, rest_copy, i, radius);
        worst_rest = std::max(worst_rest, distance(rest_copy.positions[i], rest.positions[o]));
        worst_pose = std::max(worst_pose, distance(pose_copy.positions[i], pose.positions[o]));
    }
    // The other way round: every original vertex is still there (the fixtures have no vertex
    // outside a triangle, which Draco would drop).
    size_t without_copy = 0;
    for (const Point& p : rest.positions)
        if (distance(p, rest_copy.positions[copy.nearest(p)]) > radius) ++without_copy;
    std::printf(
        "%s %s: %zu vertices, %zu in the copy; %zu original vertices have none in the copy; max "
        "|dp| at the stored pose %.2g, posed (%s) %.2g of the diagonal %.4g\n",
        c.fixture.c_str(), codec.name.c_str(), rest.positions.size(), rest_copy.positions.size(),
        without_copy, worst_rest / size, c.pose_args.c_str(), worst_pose / size, size);
    EXPECT_EQ(without_copy, 0u);
    EXPECT_LE(worst_rest, radius);
    EXPECT_LE(worst_pose, codec.posed_bound * size);
}

// The limbs of a bake: name, whether modelled, joints. Joints without names are reported by node
// index, which gltfpack shifts by the nodes it inserts, so only that they are unnamed counts.
std::vector<std::string> baked_limbs(const fs::path& file, const fs::path& dir) {
    const fs::path report = dir / "report.json";
    std::string log;
    EXPECT_EQ(sweepskin("bake " + shell_word(file.string()) + " -o " +
                            shell_word((dir / "out.sweep").string()) + " --report " +
                            shell_word(report.string()),
                        &log),
              0)
        << log;
    std::vector<std::string> limbs;
    std::ifstream in(report);
    if (!in) return limbs;
    const json doc = json::parse(in);
    for (const json& limb : doc.at("limbs")) {
        std::string line = limb.at("name").get<std::string>() +
                           (limb.at("modelled").get<bool>() ? " modelled:" : " skinned:");
        for (const json& joint : limb.at("joints")) {
            const std::string name = joint.get<std::string>();
            line += " " + (name.rfind('#', 0) == 0 ? std::string("(unnamed)") : name);
        }
        limbs.push_back(line);
    }
    return limbs;
}

class CompressedBake : public Compressed {};

TEST_P(CompressedBake, FindsTheSameLimbs) {
    const std::vector<std::string> limbs = baked_limbs(original_, dir_);
    ASSERT_FALSE(limbs.empty());
    EXPECT_EQ(baked_limbs(compressed_, dir_), limbs);
}

// The first five have limbs for the baker to find (RiggedFigure's are found, not modelled).
const Case kCases[] = {
    {"mannequiny.glb", "--clip walk --time 0.5"},
    {"RobotExpressive.glb", "--clip Dance --time 1.0"},
    {"CesiumMan.glb", "--clip 0 --time 1.37"},
    {"RiggedFigure.glb", "--clip 0 --time 0.4"},
    {"quaternius_men_casual.glb", "--rotate UpperArm.L=0,0,1,60 --rotate LowerLeg.R=1,0,0,45"},
    {"RiggedSimple.glb", "--clip 0 --time 1.0"},
    {"kenney_character.glb", "--clip walk --time 0.2"},
    {"SimpleSkin.gltf", "--clip 0 --time 1.25"},
};

std::string case_name(const ::testing::TestParamInfo<std::tuple<Case, Codec>>& info) {
    const auto& [c, codec] = info.param;
    std::string name = fs::path(c.fixture).stem().string() + "_" + codec.name;
    for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return name;
}

INSTANTIATE_TEST_SUITE_P(Fixtures, Compressed,
                         ::testing::Combine(::testing::ValuesIn(kCases),
                                            ::testing::Values(kDraco, kMeshopt)),
                         case_name);
INSTANTIATE_TEST_SUITE_P(Fixtures, CompressedBake,
                         ::testing::Combine(::testing::ValuesIn(kCases, kCases + 5),
                                            ::testing::Values(kDraco, kMeshopt)),
                         case_name);

}  // namespace
