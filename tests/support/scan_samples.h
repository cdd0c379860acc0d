// Scans for the tests: a deterministic stand-in for a scanner that spreads points over a mesh's
// faces, a character's meshes posed by the runtime as one scan, and a writer for the binary PLY
// files `sweepskin` reads.
#pragma once

#include <cstddef>
#include <string>

#include "sweepskin/baker/scan.h"
#include "sweepskin/scene.h"

namespace sweepskin::testing {

// About `count` points spread over the faces by area; no normals, no faces.
baker::ScanGeometry point_cloud(const baker::ScanGeometry& mesh, size_t count);

// Every mesh primitive of `scene` deformed by `pose` (after update_matrices) with linear blend
// skinning, in the order Scene stores them, as one scan with normals and triangles.
baker::ScanGeometry posed_scan(const Scene& scene, const ScenePose& pose);

// quaternius_men_casual at its bind pose (set_bind_pose_per_skin) with its legs together, posed
// through the runtime: each hip (UpperLeg) turned inwards by `hip_degrees` about the forward axis
// and each knee (LowerLeg) back out by twice that, so that the thighs touch down to the knees
// (at 9 degrees from 24 % of the height up, the knees at 28 %) while the feet keep their place.
// `pose` gets the posed skeleton.
baker::ScanGeometry quaternius_with_legs_together(const Scene& quaternius, float hip_degrees,
                                                  ScenePose* pose);

// Writes a binary little-endian PLY: the vertices, and the triangles when the scan has any;
// false if it cannot.
bool write_ply(const std::string& path, const baker::ScanGeometry& scan);

}  // namespace sweepskin::testing
