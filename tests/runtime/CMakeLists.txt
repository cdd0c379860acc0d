sweepskin_add_test(runtime_tests
  allocation_test.cpp
  asset_test.cpp
  clip_test.cpp
  closed_surface_test.cpp
  dual_quaternion_skinning_test.cpp
  lattice_test.cpp
  limb_test.cpp
  scene_test.cpp
  skeleton_test.cpp
  section_kernels_test.cpp
  skinning_test.cpp
  sweep_deformer_test.cpp)
# The sweep deformer is tested on assets the baker makes from real and synthetic characters.
target_link_libraries(runtime_tests PRIVATE sweepskin::runtime sweepskin::baker sweepskin::gltf sweepskin_test_support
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
