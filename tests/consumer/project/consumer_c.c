/* The C API's share of the consumer (consumer.cpp): the same asset and clip frame through
 * sweepskin::c, compiled as C. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sweepskin/sweepskin.h"

/* Loads `path`, deforms clip 0 at `time` with the sweep into positions and normals (24-byte
 * records), and returns the largest distance of its positions from `expected` (count * 3
 * floats), or -1 with a message on failure. */
float c_api_frame_difference(const char* path, float time, const float* expected, size_t count) {
    sweepskin_asset* asset = NULL;
    sweepskin_instance* instance = NULL;
    sweepskin_scratch* scratch = NULL;
    sweepskin_asset_info info;
    float* vertices = NULL;
    float largest = -1;
    sweepskin_asset_info_init(&info);
    if (sweepskin_asset_load_file(path, &asset) != SWEEPSKIN_OK ||
        sweepskin_asset_get_info(asset, &info) != SWEEPSKIN_OK || info.vertex_count != count ||
        sweepskin_instance_create(asset, NULL, &instance) != SWEEPSKIN_OK ||
        sweepskin_scratch_create(asset, &scratch) != SWEEPSKIN_OK ||
        sweepskin_instance_pose_clip(instance, 0, time) != SWEEPSKIN_OK ||
        sweepskin_instance_update(instance, scratch) != SWEEPSKIN_OK ||
        !(vertices = malloc(count * 24)) ||
        sweepskin_instance_deform(instance, scratch, vertices, count * 24, 0, count) !=
            SWEEPSKIN_OK) {
        fprintf(stderr, "C API: %s\n", sweepskin_last_error());
    } else {
        size_t i;
        largest = 0;
        for (i = 0; i < count; ++i) {
            const float dx = vertices[6 * i] - expected[3 * i];
            const float dy = vertices[6 * i + 1] - expected[3 * i + 1];
            const float dz = vertices[6 * i + 2] - expected[3 * i + 2];
            const float d = sqrtf(dx * dx + dy * dy + dz * dz);
            if (d > largest) largest = d;
        }
    }
    free(vertices);
    sweepskin_scratch_destroy(scratch);
    sweepskin_instance_destroy(instance);
    sweepskin_asset_destroy(asset);
    return largest;
}
