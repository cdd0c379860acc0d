// Paper §4.1 on a scan: the body's axes and the crotch, armpit and shoulder points from their
// geometric definitions, found on horizontal slices of points sampled over the surface.
// Coordinates here are the body's own: x to the character's left, y up, z forward.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "sweepskin/baker/scan.h"

namespace sweepskin::baker {

struct BodyAxes {
    glm::vec3 left, up, forward;  // unit, in scan coordinates; left = up x forward
    glm::vec3 to_body(const glm::vec3& p) const;
    glm::vec3 to_scan(const glm::vec3& b) const;
};

// Points spread over the surface (vertices plus area-weighted samples of the faces; a point
// cloud as it is, thinned when huge), in body coordinates once `axes` are known.
struct BodySamples {
    std::vector<glm::vec3> points;
    glm::vec3 min{0.0f}, max{0.0f};
    float height = 0.0f;  // max.y - min.y
    float cell = 0.0f;    // the grid spacing of slices and voxels
};

std::vector<glm::vec3> surface_samples(const ScanGeometry& scan);

// The up axis: the coordinate axis along which one end of the body is two blobs (the feet) and
// the other one (the head); forward: the way the feet stick out from the shins.
BodyAxes find_axes(const std::vector<glm::vec3>& samples, const glm::vec3* given_up,
                   std::vector<std::string>* notes);

BodySamples to_body(const std::vector<glm::vec3>& samples, const BodyAxes& axes);

struct FeaturePoints {
    glm::vec3 crotch, armpit[2], shoulder[2];  // body coordinates; [0] left, [1] right
    // The rule that placed the crotch, and the rules that put it elsewhere (their positions in
    // body coordinates); the armpits and shoulder points have one rule each.
    std::string crotch_rule = "given";
    std::vector<RigDisagreement> disagreements;
};

// Distance beyond which two rules disagree, as a fraction of the height: the precision the
// detection aims at.
constexpr float kDisagreement = 0.03f;

// Crotch: where the two legs, followed up from the shins, merge ("legs_merge"), raised to where
// the merged sections stop being two thighs side by side ("pelvis_sections"), or at a standing
// human's share of the armpits' height when both lie implausibly low ("armpit_proportions").
// Armpits: where the torso's cross-section suddenly widens on each side (the arm joins it).
// Shoulders: the top of the body above each armpit. Given points (body coordinates) are kept and
// steer what follows them.
bool find_feature_points(const BodySamples& body, const Rig& given, const BodyAxes& axes,
                         FeaturePoints* points, std::string* error);

// Which of `points` (body coordinates) lie in one limb: beyond its cut (the plane x = armpit and
// above the crotch for arms, so a hand near a thigh stays apart; below the crotch on its side for
// legs) in the voxels of the samples connected to the
// cut. limb_samples: the samples themselves that do.
std::vector<char> in_limb(const BodySamples& body, const FeaturePoints& points, bool arm, int side,
                          const std::vector<glm::vec3>& query);
std::vector<glm::vec3> limb_samples(const BodySamples& body, const FeaturePoints& points, bool arm,
                                    int side);

// The axes and feature points a rig holds (up as given, left from the right shoulder point to
// the left one); false with the reason when it lacks them.
bool rig_body(const Rig& rig, BodyAxes* axes, FeaturePoints* points, std::string* error);

}  // namespace sweepskin::baker
