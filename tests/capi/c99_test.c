/* The C API from C99 (-std=c99 -pedantic -Werror): the docs' frame snippet runs on a baked
 * character and writes unit normals and finite positions within the character's reach, and the
 * clip moves them; then C sees the errors of a missing file, a dead handle and a short buffer. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweepskin/sweepskin.h"

#include "c_api_example.h"

static int failures = 0;

static void check(int condition, const char* what) {
    if (!condition) {
        fprintf(stderr, "c99_test: %s\n", what);
        ++failures;
    }
}

int main(int argc, char** argv) {
    sweepskin_asset* asset = NULL;
    sweepskin_asset_info info;
    float *played, *rest;
    size_t bytes, v, moved = 0;
    sweepskin_instance* character = NULL;
    if (argc != 2) return 2;
    check(strcmp(sweepskin_version(), "") != 0, "a version");
    check(sweepskin_asset_load_file(argv[1], &asset) == SWEEPSKIN_OK, "the asset loads");
    sweepskin_asset_info_init(&info);
    check(sweepskin_asset_get_info(asset, &info) == SWEEPSKIN_OK, "its info");
    bytes = info.vertex_count * 32;
    played = malloc(bytes);
    rest = malloc(bytes);
    check(played && rest && info.vertex_count > 0, "memory");
    if (failures) return 1;
    check(play(argv[1], played, bytes) == SWEEPSKIN_OK, "the snippet plays");
    check(sweepskin_instance_create(asset, NULL, &character) == SWEEPSKIN_OK, "an instance");
    check(sweepskin_instance_update(character, NULL) == SWEEPSKIN_INVALID_HANDLE,
          "the sweep needs a scratch");
    check(sweepskin_instance_set_deformer(character, SWEEPSKIN_DEFORMER_LBS) == SWEEPSKIN_OK &&
              sweepskin_instance_update(character, NULL) == SWEEPSKIN_OK &&
              sweepskin_instance_deform(character, NULL, rest, bytes / 32 * 24, 0,
                                        info.vertex_count) == SWEEPSKIN_OK,
          "the rest pose skins");
    for (v = 0; v < info.vertex_count; ++v) {
        const float* p = played + 8 * v;
        const float* n = p + 3;
        const float* r = rest + 6 * v;
        const float length = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        check(fabsf(length - 1.0f) < 1e-3f, "unit normals");
        check(isfinite(p[0]) && fabsf(p[0]) < 4 * info.height && fabsf(p[1]) < 4 * info.height &&
                  fabsf(p[2]) < 4 * info.height,
              "positions within the character's reach");
        if (fabsf(p[0] - r[0]) + fabsf(p[1] - r[1]) + fabsf(p[2] - r[2]) > 1e-3f * info.height)
            ++moved;
    }
    check(moved > info.vertex_count / 10, "the clip moves the character");
    check(sweepskin_instance_deform(character, NULL, rest, 24, 0, info.vertex_count) ==
              SWEEPSKIN_INVALID_ARGUMENT,
          "a short buffer is refused");
    check(strstr(sweepskin_last_error(), argv[1]) == sweepskin_last_error(),
          "the error names the file");
    check(sweepskin_instance_destroy(character) == SWEEPSKIN_OK, "destroyed");
    check(play("/no/such.sweep", played, bytes) == SWEEPSKIN_FILE_ERROR, "a missing file");
    check(strstr(sweepskin_last_error(), "/no/such.sweep") != NULL, "named");
    check(sweepskin_asset_destroy(asset) == SWEEPSKIN_OK, "the asset is destroyed");
    free(played);
    free(rest);
    if (failures == 0) printf("c99_test: all checks passed\n");
    return failures ? 1 : 0;
}
