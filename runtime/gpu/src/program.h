// Shader programs from sources embedded at build time (cmake/embed_shaders.cmake): this library's
// compute kernels, and through sweepskin_gpu_internal sweepskin::render's draw programs, so the
// two share one way of compiling and reporting a driver's errors.
#pragma once

#include <string>

#include <epoxy/gl.h>

#include "sweepskin/export.h"

namespace sweepskin::gpu {

namespace shaders {
extern const char* const kSkinKernel;
extern const char* const kSweepKernel;
// runtime/internal/sweepskin/internal/sweep_math.h, compiled as GLSL (SWEEPSKIN_GLSL defined)
// in front of kSweepKernel, which calls its formulas.
extern const char* const kSweepMath;
}  // namespace shaders

// Compiles and links one compute shader. `defines` ("#define NAME VALUE\n" lines, and shared
// code such as kSweepMath) go after the source's #version line, which GLSL requires first.
// Returns 0 with the driver's log in `error`.
GLuint compile_compute(const char* name, const char* source, const std::string& defines,
                       std::string* error);

// Compiles and links a vertex and a fragment shader into one draw program. Returns 0 with the
// driver's log in `error`.
SWEEPSKIN_GPU_API GLuint compile_draw(const char* name, const char* vertex_source,
                                      const char* fragment_source, std::string* error);

}  // namespace sweepskin::gpu
