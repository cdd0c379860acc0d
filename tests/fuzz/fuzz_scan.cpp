// The scan readers (baker/src/scan_input.cpp), one target per format: SWEEPSKIN_FUZZ_EXTENSION
// is the input file's extension (".obj", ".ply", ".off"), which with the first bytes picks the
// reader. Every input loads or gets one sentence naming the file; a loaded scan holds finite
// positions, one normal per position or none, and faces whose indices are in range.
#include <cmath>
#include <cstdio>
#include <string>

#include "fuzz_target.h"
#include "sweepskin/baker/scan.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sweepskin::fuzz::write_input(data, size, SWEEPSKIN_FUZZ_EXTENSION);
    sweepskin::baker::ScanGeometry scan;
    std::string error;
    const bool loaded = sweepskin::baker::load_scan(path, &scan, &error);
    std::remove(path.c_str());
    if (!loaded) {
        SWEEPSKIN_FUZZ_CHECK(sweepskin::fuzz::one_sentence(error, path),
                             "the error names the file");
        return 0;
    }
    for (const glm::vec3& p : scan.positions)
        SWEEPSKIN_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                             "positions are finite");
    SWEEPSKIN_FUZZ_CHECK(scan.normals.empty() || scan.normals.size() == scan.positions.size(),
                         "one normal per position or none");
    for (const auto& face : scan.faces)
        for (const uint32_t v : face)
            SWEEPSKIN_FUZZ_CHECK(v < scan.positions.size(), "face indices are in range");
    return 0;
}
