// PNG pictures in tests of the tools that draw them (sweepskin render, the viewer): decoding
// (stb_image, compiled into the one test file per program that includes this) and counts of the
// pixels that show the character or differ between two pictures.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace sweepskin::testing {

struct Picture {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;
};

// The file's pixels as RGB, or an empty picture when it cannot be read.
inline Picture load_png(const std::filesystem::path& path) {
    Picture p;
    int channels = 0;
    stbi_uc* data = stbi_load(path.c_str(), &p.width, &p.height, &channels, 3);
    if (data) p.rgb.assign(data, data + size_t(3) * p.width * p.height);
    stbi_image_free(data);
    return p;
}

// Pixels of the clay-coloured character: clearly redder than blue, which neither the blue-grey
// sky nor the grey ground is.
inline size_t character_pixels(const Picture& p) {
    size_t count = 0;
    for (size_t i = 0; i + 2 < p.rgb.size(); i += 3)
        count += int(p.rgb[i]) - int(p.rgb[i + 2]) > 30;
    return count;
}

// Pixels where some channel differs by more than `threshold`.
inline size_t differing_pixels(const Picture& a, const Picture& b, int threshold) {
    size_t count = 0;
    for (size_t i = 0; i + 2 < a.rgb.size() && i + 2 < b.rgb.size(); i += 3)
        count += std::abs(int(a.rgb[i]) - int(b.rgb[i])) > threshold ||
                 std::abs(int(a.rgb[i + 1]) - int(b.rgb[i + 1])) > threshold ||
                 std::abs(int(a.rgb[i + 2]) - int(b.rgb[i + 2])) > threshold;
    return count;
}

}  // namespace sweepskin::testing
