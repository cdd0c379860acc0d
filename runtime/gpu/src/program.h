// Compute programs from the kernels embedded at build time (cmake/embed_shader.cmake).
#pragma once

#include <string>

#include <epoxy/gl.h>

namespace sweepskin::gpu {

namespace shaders {
extern const char* const kSkinKernel;
extern const char* const kSweepKernel;
extern const char* const kMeshVertex;
extern const char* const kMeshFragment;
extern const char* const kBackdropVertex;
extern const char* const kBackdropFragment;
extern const char* const kTextVertex;
extern const char* const kTextFragment;
}  // namespace shaders

// Compiles and links one compute shader. `defines` ("#define NAME VALUE\n" lines) go after the
// source's #version line, which GLSL requires first. Returns 0 with the driver's log in `error`.
GLuint compile_compute(const char* name, const char* source, const std::string& defines,
                       std::string* error);

// Compiles and links a vertex and a fragment shader into one draw program. Returns 0 with the
// driver's log in `error`.
GLuint compile_draw(const char* name, const char* vertex_source, const char* fragment_source,
                    std::string* error);

}  // namespace sweepskin::gpu
