// Point clouds for the scan tests: a deterministic stand-in for a scanner that spreads points
// over a mesh's faces, and a writer for the binary PLY files `sweepskin` reads.
#pragma once

#include <cstddef>
#include <string>

#include "sweepskin/baker/scan.h"

namespace sweepskin::testing {

// About `count` points spread over the faces by area; no normals, no faces.
baker::ScanGeometry point_cloud(const baker::ScanGeometry& mesh, size_t count);

// Writes the points as a binary little-endian PLY with vertices only; false if it cannot.
bool write_ply(const std::string& path, const baker::ScanGeometry& cloud);

}  // namespace sweepskin::testing
