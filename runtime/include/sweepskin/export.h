// What each sweepskin library exports when it is built shared (BUILD_SHARED_LIBS): the libraries
// compile with hidden visibility, so a declaration is visible outside its library only when its
// library's macro marks it. Static builds define SWEEPSKIN_STATIC (for the libraries and their
// users; CMake does it), where the macros are empty and a shared library built on the static
// ones (the C API's) exports none of their symbols.
#pragma once

#if defined(SWEEPSKIN_STATIC)
#define SWEEPSKIN_EXPORT
#define SWEEPSKIN_IMPORT
#elif defined(_WIN32)
#define SWEEPSKIN_EXPORT __declspec(dllexport)
#define SWEEPSKIN_IMPORT __declspec(dllimport)
#else
#define SWEEPSKIN_EXPORT __attribute__((visibility("default")))
#define SWEEPSKIN_IMPORT __attribute__((visibility("default")))
#endif

// CMake defines TARGET_EXPORTS while it compiles the sources of the shared library TARGET.
#if defined(sweepskin_runtime_EXPORTS)
#define SWEEPSKIN_RUNTIME_API SWEEPSKIN_EXPORT
#else
#define SWEEPSKIN_RUNTIME_API SWEEPSKIN_IMPORT
#endif
#if defined(sweepskin_gltf_EXPORTS)
#define SWEEPSKIN_GLTF_API SWEEPSKIN_EXPORT
#else
#define SWEEPSKIN_GLTF_API SWEEPSKIN_IMPORT
#endif
#if defined(sweepskin_gpu_EXPORTS)
#define SWEEPSKIN_GPU_API SWEEPSKIN_EXPORT
#else
#define SWEEPSKIN_GPU_API SWEEPSKIN_IMPORT
#endif
#if defined(sweepskin_render_EXPORTS)
#define SWEEPSKIN_RENDER_API SWEEPSKIN_EXPORT
#else
#define SWEEPSKIN_RENDER_API SWEEPSKIN_IMPORT
#endif
#if defined(sweepskin_baker_EXPORTS)
#define SWEEPSKIN_BAKER_API SWEEPSKIN_EXPORT
#else
#define SWEEPSKIN_BAKER_API SWEEPSKIN_IMPORT
#endif
