// The draw shaders embedded at build time (render/CMakeLists.txt, cmake/embed_shaders.cmake), in
// a namespace of their own so they never collide with sweepskin::gpu's kernels.
#pragma once

namespace sweepskin::render::shaders {
extern const char* const kMeshVertex;
extern const char* const kMeshFragment;
extern const char* const kBackdropVertex;
extern const char* const kBackdropFragment;
extern const char* const kTextVertex;
extern const char* const kTextFragment;
}  // namespace sweepskin::render::shaders
