# sweepskin::gpu — the GL 4.3 compute backend: the same deformation as the CPU runtime, written
# into a GL buffer that draws as a vertex buffer, and live lattices evaluated by OpenSubdiv's GL
# compute evaluator. GL entry points come from libepoxy, headless contexts from EGL. Its compute
# kernels (shaders/*.comp) are compiled into the library as strings. Drawing that buffer is
# sweepskin::render's (render/), which shares the shader compile helpers of program.h.
add_library(sweepskin_gpu
  src/context.cpp
  src/deformer.cpp
  src/lattice_evaluator.cpp
  src/program.cpp)
sweepskin_library(sweepskin_gpu gpu HEADERS include)
# Each shader file and the name of its string in sweepskin::gpu::shaders (program.h); sweep.comp
# is compiled after the sweep's per-vertex formulas, which the CPU runtime shares.
sweepskin_embed_shaders(sweepskin_gpu NAMESPACE sweepskin::gpu::shaders SHADERS
  skin.comp kSkinKernel
  sweep.comp kSweepKernel
  ${PROJECT_SOURCE_DIR}/runtime/internal/sweepskin/internal/sweep_math.h kSweepMath)
target_include_directories(sweepskin_gpu PRIVATE src)
target_link_libraries(sweepskin_gpu PUBLIC sweepskin::runtime
  PRIVATE $<BUILD_INTERFACE:sweepskin_runtime_internal> PkgConfig::EPOXY PkgConfig::EGL
          OpenSubdiv::osdGPU)

# program.h for the libraries built on this one (sweepskin::render) rather than a copy: its
# helpers are defined in sweepskin_gpu. Not for applications, so not a sweepskin:: name.
add_library(sweepskin_gpu_internal INTERFACE)
target_include_directories(sweepskin_gpu_internal INTERFACE src)
target_link_libraries(sweepskin_gpu_internal INTERFACE sweepskin_gpu PkgConfig::EPOXY)
