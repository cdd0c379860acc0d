// A scan as the commands take it: the geometry (sweepskin::baker::load_scan), the rig file given
// with --rig, and the rig detected from both (paper §4.1).
#pragma once

#include <string>

#include "sweepskin/baker/scan.h"

namespace sweepskin::cli {

struct ScanRig {
    baker::ScanGeometry geometry;
    baker::Rig rig;
};

// Loads `path`, reads `rig_path` when not empty and detects what it leaves out; notes go to
// stderr as warnings. Throws CommandError with one sentence on failure.
ScanRig load_scan_rig(const std::string& path, const std::string& rig_path);

}  // namespace sweepskin::cli
