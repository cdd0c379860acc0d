#include "scan_file.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "commands.h"

namespace sweepskin::cli {

ScanRig load_scan_rig(const std::string& path, const std::string& rig_path) {
    ScanRig out;
    std::string error;
    if (!baker::load_scan(path, &out.geometry, &error)) throw CommandError(error);
    baker::Rig given;
    if (!rig_path.empty()) {
        std::ifstream in(rig_path, std::ios::binary);
        if (!in) throw CommandError(rig_path + ": cannot be opened.");
        std::ostringstream text;
        text << in.rdbuf();
        if (!baker::parse_rig(text.str(), rig_path, &given, &error)) throw CommandError(error);
    }
    std::vector<std::string> notes;
    if (!baker::detect_rig(out.geometry, given, &out.rig, &notes, &error))
        throw CommandError(error);
    for (const std::string& n : notes)
        std::fprintf(stderr, "warning: %s: %s\n", path.c_str(), n.c_str());
    return out;
}

}  // namespace sweepskin::cli
