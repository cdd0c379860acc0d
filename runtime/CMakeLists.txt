# sweepskin::runtime — per-frame evaluation; GLM in its headers, zlib and OpenSubdiv inside (the
# displacement lattices). Public headers never include tinygltf or Eigen.
# The layout of the sweep's runtime data behind the opaque SweepRig and SweepState, shared with
# sweepskin::gpu and the tests; never part of a public interface.
add_library(sweepskin_runtime_internal INTERFACE)
target_include_directories(sweepskin_runtime_internal INTERFACE internal)

add_library(sweepskin_runtime
  src/asset.cpp
  src/character.cpp
  src/clip.cpp
  src/closed_surface.cpp
  src/dual_quaternion_skinning.cpp
  src/file_output.cpp
  src/lattice.cpp
  src/lattice_evaluator.cpp
  src/limb.cpp
  src/limb_motion.cpp
  src/morph.cpp
  src/scene.cpp
  src/skeleton.cpp
  src/skinning.cpp
  src/section_blend.cpp
  src/rig_layout.cpp
  src/spline.cpp
  src/sweep_detail.cpp
  src/sweep_frame.cpp
  src/sweep_job.cpp
  src/sweep_rig.cpp
  src/sweep_volume.cpp
  src/tessellate.cpp
  src/transform.cpp)
sweepskin_library(sweepskin_runtime runtime HEADERS include)
# The sweep's kernels eight lanes wide, chosen at run time where the CPU has AVX.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(sweepskin_runtime PRIVATE src/section_blend_avx.cpp)
  set_source_files_properties(src/section_blend_avx.cpp PROPERTIES COMPILE_OPTIONS -mavx)
  target_compile_definitions(sweepskin_runtime PRIVATE SWEEPSKIN_AVX_KERNELS)
endif()
target_link_libraries(sweepskin_runtime PUBLIC glm::glm
  PRIVATE $<BUILD_INTERFACE:sweepskin_runtime_internal> ZLIB::ZLIB OpenSubdiv::osdCPU)

# sweepskin::gltf — characters and clips from glTF 2.0 files, usable without the baker; Draco and
# meshoptimizer decode compressed files.
add_library(sweepskin_gltf
  gltf/src/accessor.cpp
  gltf/src/animation.cpp
  gltf/src/compression.cpp
  gltf/src/glb.cpp
  gltf/src/load.cpp
  gltf/src/save.cpp
  gltf/src/sweep_extension.cpp
  gltf/src/tiny_gltf.cpp)
sweepskin_library(sweepskin_gltf gltf HEADERS gltf/include)
# tinygltf's header only (see tiny_gltf.cpp for why not its library); images are neither decoded
# nor written, so without stb_image.
target_include_directories(sweepskin_gltf PRIVATE gltf/src
  $<TARGET_PROPERTY:TinyGLTF::TinyGLTF,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(sweepskin_gltf PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
target_link_libraries(sweepskin_gltf PUBLIC sweepskin::runtime
  PRIVATE draco::draco meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)

if(SWEEPSKIN_BUILD_GPU)
  add_subdirectory(gpu)
endif()
