#include "character_file.h"

#include <cstdio>

#include "commands.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::cli {

CharacterFile load_character(const std::string& path) {
    CharacterFile c;
    std::string error;
    std::vector<std::string> warnings;
    if (!gltf::load_character(path, &c.asset, &c.baked, &error, &warnings))
        throw CommandError(error);
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    return c;
}

}  // namespace sweepskin::cli
