# One test program per source folder; tests/data holds the real fixtures (see LICENSES.md).
include(GoogleTest)
include(readme_snippet.cmake)
set(SWEEPSKIN_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")

# sweepskin_add_test(NAME SOURCE... [THREADS] [FIXTURES_REQUIRED FIXTURE...] [ENVIRONMENT VAR=VALUE...]):
# the fixtures are CTest tests that make what the test reads (FIXTURES_SETUP). With THREADS, the
# program's tests named *Threads* (they run the runtime on several threads) get the label
# "threads", and the ThreadSanitizer build (SWEEPSKIN_TSAN) registers only those.
function(sweepskin_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "THREADS" "" "FIXTURES_REQUIRED;ENVIRONMENT")
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE SWEEPSKIN_TEST_DATA="${SWEEPSKIN_TEST_DATA}"
    SWEEPSKIN_COMPRESSED_DATA="${SWEEPSKIN_COMPRESSED_DATA}")
  sweepskin_target_defaults(${name})
  set(properties TIMEOUT 600)
  if(ARG_FIXTURES_REQUIRED)
    list(APPEND properties FIXTURES_REQUIRED "${ARG_FIXTURES_REQUIRED}")
  endif()
  if(ARG_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${ARG_ENVIRONMENT}")
  endif()
  if(NOT ARG_THREADS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES ${properties})
    return()
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES TEST_FILTER "*Threads*"
                       PROPERTIES ${properties} LABELS threads)
  if(NOT SWEEPSKIN_TSAN)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES TEST_FILTER "-*Threads*"
                         PROPERTIES ${properties})
  endif()
endfunction()

# Mesa's software driver, which EGL and Xvfb's GLX load. Tests that draw preload it: Mesa unloads
# it at exit, and LeakSanitizer's tracer then crashed walking its threads (ASan builds).
find_file(SWEEPSKIN_MESA_DRIVER swrast_dri.so
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri /usr/lib64/dri /usr/lib/dri
          NO_DEFAULT_PATH)
if(NOT SWEEPSKIN_MESA_DRIVER)
  set(SWEEPSKIN_MESA_DRIVER "")
endif()

# Compressed copies of the fixtures, as published for the web (tests/reference/
# compress_fixtures.mjs: gltf-pipeline's Draco, gltfpack's meshopt), made once per ctest run for
# the tests that require the fixture compressed_fixtures.
set(SWEEPSKIN_COMPRESSED_DATA "${CMAKE_CURRENT_BINARY_DIR}/compressed")
add_test(NAME compress_fixtures
  COMMAND node "${CMAKE_CURRENT_SOURCE_DIR}/reference/compress_fixtures.mjs"
          "${SWEEPSKIN_TEST_DATA}" "${SWEEPSKIN_COMPRESSED_DATA}")
set_tests_properties(compress_fixtures PROPERTIES FIXTURES_SETUP compressed_fixtures)

# Characters built in code, shared by the baker and runtime tests, and their vertices deformed on
# the CPU as the GPU and deformer tests compare them.
add_library(sweepskin_test_support STATIC support/cpu_frame.cpp support/synthetic_character.cpp)
target_include_directories(sweepskin_test_support PUBLIC support)
target_link_libraries(sweepskin_test_support PUBLIC sweepskin::runtime GTest::gtest
                                             PRIVATE sweepskin_runtime_internal)
sweepskin_target_defaults(sweepskin_test_support)
# The ThreadSanitizer build runs only the runtime's and the C API's threaded tests
# (sweepskin_add_test THREADS).
if(SWEEPSKIN_TSAN)
  add_subdirectory(runtime)
  add_subdirectory(capi)
  return()
endif()
# Point clouds sampled from meshes, for the scan tests of the baker and the tool.
add_library(sweepskin_scan_support STATIC support/scan_samples.cpp)
target_include_directories(sweepskin_scan_support PUBLIC support)
target_link_libraries(sweepskin_scan_support PUBLIC sweepskin::baker)
sweepskin_target_defaults(sweepskin_scan_support)
add_executable(sample_cloud support/sample_cloud.cpp)
target_link_libraries(sample_cloud PRIVATE sweepskin_scan_support)
sweepskin_target_defaults(sample_cloud)
if(SWEEPSKIN_BUILD_GPU)
  # The headless GL context of the GPU and renderer tests (SWEEPSKIN_SKIP_WITHOUT_GL), and what
  # their ctest entries set so Mesa's driver is preloaded (above).
  add_library(sweepskin_gl_test_support STATIC support/gl_context.cpp)
  target_include_directories(sweepskin_gl_test_support PUBLIC support)
  target_link_libraries(sweepskin_gl_test_support PUBLIC sweepskin::gpu GTest::gtest
                        PRIVATE PkgConfig::EPOXY)
  sweepskin_target_defaults(sweepskin_gl_test_support)
  set(SWEEPSKIN_GL_TEST_ENVIRONMENT)
  if(SWEEPSKIN_MESA_DRIVER)
    set(SWEEPSKIN_GL_TEST_ENVIRONMENT ENVIRONMENT "LD_PRELOAD=${SWEEPSKIN_MESA_DRIVER}")
  endif()
endif()

add_subdirectory(runtime)
add_subdirectory(baker)
add_subdirectory(gltf)
add_subdirectory(capi)
if(TARGET sweepskin)  # SWEEPSKIN_BUILD_TOOLS
  add_subdirectory(tools)
endif()
add_subdirectory(fuzz)  # the fuzz targets' replays of their corpus and regression inputs
if(SWEEPSKIN_BUILD_GPU)
  add_subdirectory(gpu)
  add_subdirectory(render)
  if(TARGET sweepskin-viewer AND TARGET sweepskin)  # SWEEPSKIN_BUILD_SAMPLES, _TOOLS
    add_subdirectory(samples)
  endif()
endif()
# Applications built on the libraries three ways: from the installed package, add_subdirectory
# and FetchContent.
add_subdirectory(consumer)
