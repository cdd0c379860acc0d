# The GL compute backend against the CPU runtime on every fixture. Runs in a headless EGL context
# (Mesa's llvmpipe where there is no GPU, docs/design.md §6) and skips when none can be created.
sweepskin_add_test(gpu_tests allocation_test.cpp deformer_test.cpp lattice_evaluator_test.cpp
                   output_binding_test.cpp ${SWEEPSKIN_GL_TEST_ENVIRONMENT})
target_link_libraries(gpu_tests PRIVATE sweepskin::gpu sweepskin_runtime_internal sweepskin::baker sweepskin::gltf sweepskin_test_support
                                        sweepskin_gl_test_support PkgConfig::EPOXY)
