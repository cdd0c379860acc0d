# The GLFW viewer under Xvfb: it opens a character, draws frames and saves a screenshot.
sweepskin_add_test(viewer_test viewer_test.cpp)
# viewer_test.cpp preloads Mesa's driver (tests/CMakeLists.txt) into the viewer for the leak check.
target_compile_definitions(viewer_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_VIEWER="$<TARGET_FILE:sweepskin-viewer>"
  SWEEPSKIN_LEAK_SUPPRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/x11_leaks.supp"
  SWEEPSKIN_MESA_DRIVER="${SWEEPSKIN_MESA_DRIVER}")
target_include_directories(viewer_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/tools ${STB_INCLUDE_DIR})
add_dependencies(viewer_test sweepskin sweepskin-viewer)

# The engine loop's crowd on both backends against each character deformed alone, and its
# executable (GPU parts skip without a GL 4.3 context).
sweepskin_add_test(engine_loop_test engine_loop_test.cpp THREADS ${SWEEPSKIN_GL_TEST_ENVIRONMENT})
target_link_libraries(engine_loop_test PRIVATE sweepskin_engine_loop sweepskin_gl_test_support
                                               PkgConfig::EPOXY)
target_compile_definitions(engine_loop_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_ENGINE_LOOP="$<TARGET_FILE:sweepskin-engine-loop>")
target_include_directories(engine_loop_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/tools)
add_dependencies(engine_loop_test sweepskin-engine-loop)
