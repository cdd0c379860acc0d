# The README's "Using the runtime" example as it is written there: the code block after its
# readme-example marker, compiled into the runtime tests (readme_example_test.cpp runs it).
sweepskin_readme_snippet(example readme-example cpp)
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp"
     CONTENT "// Extracted from README.md by tests/runtime/CMakeLists.txt.\n#include <string>\n#include <vector>\n\n#include \"sweepskin/character.h\"\n\n@example@\n"
     @ONLY)

# The sources with tests on threads (named *Threads*), all the ThreadSanitizer build compiles.
set(thread_sources
  character_test.cpp
  dual_quaternion_skinning_test.cpp
  skinning_test.cpp
  sweep_deformer_test.cpp)
if(NOT SWEEPSKIN_TSAN)
  set(other_sources
    allocation_test.cpp
    asset_test.cpp
    clip_test.cpp
    closed_surface_test.cpp
    file_output_test.cpp
    lattice_test.cpp
    limb_test.cpp
    readme_example_test.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp
    scene_test.cpp
    skeleton_test.cpp
    section_kernels_test.cpp
    tangent_test.cpp)
endif()
sweepskin_add_test(runtime_tests THREADS ${thread_sources} ${other_sources})
# The sweep deformer is tested on assets the baker makes from real and synthetic characters.
target_link_libraries(runtime_tests PRIVATE sweepskin::runtime sweepskin_runtime_internal sweepskin::baker sweepskin::gltf sweepskin_test_support ZLIB::ZLIB
                                            Threads::Threads)
# section_kernels_test reaches the kernels' internal width switch (runtime/src/section_blend.h).
target_include_directories(runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
get_target_property(runtime_sources sweepskin_runtime SOURCES)
if("src/section_blend_avx.cpp" IN_LIST runtime_sources)
  add_test(NAME RuntimeBuild.AvxKernelsDefineOnlyThemselves
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
                   "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:sweepskin_runtime>,|>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/avx_symbols.cmake)
endif()
