#include "character_file.h"

#include <cstdio>
#include <cstring>

#include "commands.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::cli {
namespace {

bool is_sweep_asset(const std::string& path) {
    char magic[8] = {};
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    const bool sweep = std::fread(magic, 1, 8, f) == 8 && std::memcmp(magic, "SWEEPSK", 8) == 0;
    std::fclose(f);
    return sweep;
}

}  // namespace

CharacterFile load_character(const std::string& path) {
    CharacterFile c;
    std::string error;
    if (is_sweep_asset(path)) {
        if (!load_asset(path, &c.asset, &error)) throw CommandError(error);
        c.baked = true;
        return c;
    }
    std::vector<std::string> warnings;
    if (!gltf::load(path, &c.asset.scene, &error, &warnings)) throw CommandError(error);
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    return c;
}

}  // namespace sweepskin::cli
