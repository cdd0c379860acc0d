# The GLFW viewer under Xvfb: it opens a character, draws frames and saves a screenshot.
sweepskin_add_test(viewer_test viewer_test.cpp)
# Mesa's software driver, which Xvfb's GLX loads (viewer_test.cpp preloads it for the leak check).
find_file(SWEEPSKIN_MESA_DRIVER swrast_dri.so
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri /usr/lib64/dri /usr/lib/dri
          NO_DEFAULT_PATH)
if(NOT SWEEPSKIN_MESA_DRIVER)
  set(SWEEPSKIN_MESA_DRIVER "")
endif()
target_compile_definitions(viewer_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_VIEWER="$<TARGET_FILE:sweepskin-viewer>"
  SWEEPSKIN_LEAK_SUPPRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/x11_leaks.supp"
  SWEEPSKIN_MESA_DRIVER="${SWEEPSKIN_MESA_DRIVER}")
target_include_directories(viewer_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/tools ${STB_INCLUDE_DIR})
add_dependencies(viewer_test sweepskin sweepskin-viewer)
