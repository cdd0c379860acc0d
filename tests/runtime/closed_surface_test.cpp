// The enclosed volume of closed and open surfaces, and its cubic in a motion's gain.
#include "sweepskin/closed_surface.h"

#include <gtest/gtest.h>

namespace sweepskin {
namespace {

// A unit cube as 12 outward triangles over 8 corners (corner i has coordinates of its bits).
std::vector<Triangle> cube(bool open_top) {
    const Triangle faces[12] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    std::vector<Triangle> out;
    for (int f = 0; f < 12; ++f)
        if (!open_top || (f != 2 && f != 3)) out.push_back(faces[f]);
    return out;
}

std::vector<glm::vec3> corners() {
    std::vector<glm::vec3> p;
    for (int i = 0; i < 8; ++i) p.push_back(glm::vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
    return p;
}

TEST(ClosedSurface, ClosedAndCappedCubesEncloseTheirVolume) {
    const std::vector<glm::vec3> p = corners();
    const ClosedSurface closed = close_surface(cube(false));
    EXPECT_TRUE(closed.caps.empty());
    EXPECT_NEAR(enclosed_volume(p, {}, closed, glm::vec3(0.3f, 0.2f, 0.9f))[0], 1.0, 1e-9);
    const ClosedSurface open = close_surface(cube(true));  // the top's square loop is capped
    ASSERT_EQ(open.caps.size(), 1u);
    EXPECT_EQ(open.caps[0].size(), 4u);
    EXPECT_NEAR(enclosed_volume(p, {}, open, glm::vec3(5, -2, 3))[0], 1.0, 1e-9);
}

TEST(ClosedSurface, VolumeIsACubicInTheMotionsGain) {
    const std::vector<glm::vec3> p = corners();
    std::vector<glm::vec3> motion(8);
    for (int i = 0; i < 8; ++i) motion[i] = glm::vec3(0.5f * float(i & 1), float((i >> 1) & 1), 0);
    const ClosedSurface s = close_surface(cube(true));
    const std::array<double, 4> c = enclosed_volume(p, motion, s, glm::vec3(0.5f));
    for (float g : {0.0f, 0.5f, 2.0f}) {
        std::vector<glm::vec3> moved(8);
        for (int i = 0; i < 8; ++i) moved[i] = p[i] + g * motion[i];
        // A box stretched to (1 + g/2) x (1 + g) x 1.
        const double exact = (1.0 + 0.5 * g) * (1.0 + g);
        EXPECT_NEAR(enclosed_volume(moved, {}, s, glm::vec3(0.5f))[0], exact, 1e-6);
        EXPECT_NEAR(c[0] + g * (c[1] + g * (c[2] + g * c[3])), exact, 1e-6);
    }
}

TEST(ClosedSurface, WeldingMapsCoincidentVerticesToTheLowestIndex) {
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    EXPECT_EQ(weld_positions(p), (std::vector<uint32_t>{0, 1, 0, 1, 4}));
}

}  // namespace
}  // namespace sweepskin
