# sweepskin::gpu — the GL 4.3 compute backend: the same deformation as the CPU runtime, written
# into a GL buffer that draws as a vertex buffer, live lattices evaluated by OpenSubdiv's GL
# compute evaluator, and the renderer that draws characters from that buffer (tools, viewer).
# GL entry points come from libepoxy, headless contexts from EGL. The kernels and draw shaders
# in shaders/ are compiled into the library as strings.
set(shader_dir "${PROJECT_SOURCE_DIR}/shaders")
# Each shader file and the name of its string in sweepskin::gpu::shaders (program.h).
set(shaders
  skin.comp kSkinKernel
  sweep.comp kSweepKernel
  mesh.vert kMeshVertex
  mesh.frag kMeshFragment
  backdrop.vert kBackdropVertex
  backdrop.frag kBackdropFragment
  text.vert kTextVertex
  text.frag kTextFragment)
set(embedded_sources)
while(shaders)
  list(POP_FRONT shaders shader name)
  string(REPLACE "." "_" stem "${shader}")
  set(output "${CMAKE_CURRENT_BINARY_DIR}/shaders/${stem}.cpp")
  add_custom_command(
    OUTPUT "${output}"
    COMMAND "${CMAKE_COMMAND}" -DINPUT=${shader_dir}/${shader} -DOUTPUT=${output}
            -DNAME=${name} -P "${PROJECT_SOURCE_DIR}/cmake/embed_shader.cmake"
    DEPENDS "${shader_dir}/${shader}" "${PROJECT_SOURCE_DIR}/cmake/embed_shader.cmake"
    COMMENT "Embedding shaders/${shader}"
    VERBATIM)
  list(APPEND embedded_sources "${output}")
endwhile()

add_library(sweepskin_gpu STATIC
  src/context.cpp
  src/deformer.cpp
  src/lattice_evaluator.cpp
  src/program.cpp
  src/renderer.cpp
  ${embedded_sources})
add_library(sweepskin::gpu ALIAS sweepskin_gpu)
target_include_directories(sweepskin_gpu PUBLIC include PRIVATE src ${STB_INCLUDE_DIR})
target_link_libraries(sweepskin_gpu PUBLIC sweepskin::runtime PRIVATE PkgConfig::EPOXY PkgConfig::EGL
                                                                OpenSubdiv::osdGPU)
sweepskin_target_defaults(sweepskin_gpu)
