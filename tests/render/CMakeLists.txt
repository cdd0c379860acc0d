# The renderer's pictures, drawn from the CPU runtime's vertices and from the GPU deformer's
# buffer, in the headless EGL context of the GPU tests (skipped, as they are, without one).
sweepskin_add_test(render_tests renderer_test.cpp ${SWEEPSKIN_GL_TEST_ENVIRONMENT})
target_link_libraries(render_tests PRIVATE sweepskin::render sweepskin::baker sweepskin::gltf
                                           sweepskin_gl_test_support)
