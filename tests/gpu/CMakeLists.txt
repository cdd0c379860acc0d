# The GL compute backend against the CPU runtime on every fixture. Runs in a headless EGL context
# (Mesa's llvmpipe where there is no GPU, docs/design.md §6) and skips when none can be created. The
# renderer's pictures are checked there too.
if(SWEEPSKIN_MESA_DRIVER)
  set(preload ENVIRONMENT "LD_PRELOAD=${SWEEPSKIN_MESA_DRIVER}")
endif()
sweepskin_add_test(gpu_tests gl_context.cpp allocation_test.cpp deformer_test.cpp lattice_evaluator_test.cpp
                   renderer_test.cpp ${preload})
target_link_libraries(gpu_tests PRIVATE sweepskin::gpu sweepskin::baker sweepskin::gltf sweepskin_test_support)
