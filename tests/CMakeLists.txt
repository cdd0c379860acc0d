# One test program per source folder; tests/data holds the real fixtures (see LICENSES.md).
include(GoogleTest)
set(SWEEPSKIN_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/data")

function(sweepskin_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE SWEEPSKIN_TEST_DATA="${SWEEPSKIN_TEST_DATA}")
  sweepskin_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)
endfunction()

# Characters built in code, shared by the baker and runtime tests.
add_library(sweepskin_test_support STATIC support/synthetic_character.cpp)
target_include_directories(sweepskin_test_support PUBLIC support)
target_link_libraries(sweepskin_test_support PUBLIC sweepskin::runtime)
# Point clouds sampled from meshes, for the scan tests of the baker and the tool.
add_library(sweepskin_scan_support STATIC support/scan_samples.cpp)
target_include_directories(sweepskin_scan_support PUBLIC support)
target_link_libraries(sweepskin_scan_support PUBLIC sweepskin::baker)
sweepskin_target_defaults(sweepskin_scan_support)
add_executable(sample_cloud support/sample_cloud.cpp)
target_link_libraries(sample_cloud PRIVATE sweepskin_scan_support)
sweepskin_target_defaults(sample_cloud)
sweepskin_target_defaults(sweepskin_test_support)

add_subdirectory(runtime)
add_subdirectory(baker)
add_subdirectory(gltf)
add_subdirectory(tools)
if(SWEEPSKIN_BUILD_GPU)
  add_subdirectory(gpu)
  add_subdirectory(samples)
endif()
