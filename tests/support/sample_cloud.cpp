// sample_cloud IN COUNT OUT.ply: a point cloud of about COUNT points spread over the faces of a
// scan (any file sweepskin reads), for scripts/scan_results.sh and by hand.
#include <cstdio>
#include <cstdlib>

#include "scan_samples.h"

int main(int argc, char** argv) {
    if (argc != 4 || std::atol(argv[2]) <= 0) {
        std::fprintf(stderr, "usage: sample_cloud IN COUNT OUT.ply\n");
        return 2;
    }
    sweepskin::baker::ScanGeometry mesh;
    std::string error;
    if (!sweepskin::baker::load_scan(argv[1], &mesh, &error)) {
        std::fprintf(stderr, "sample_cloud: %s\n", error.c_str());
        return 1;
    }
    const auto cloud = sweepskin::testing::point_cloud(mesh, size_t(std::atol(argv[2])));
    if (!sweepskin::testing::write_ply(argv[3], cloud)) {
        std::fprintf(stderr, "sample_cloud: %s: cannot be written.\n", argv[3]);
        return 1;
    }
    std::printf("wrote %s (%zu points)\n", argv[3], cloud.positions.size());
    return 0;
}
