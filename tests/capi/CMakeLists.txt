# The C API from C++ (against the C++ API), from a C99 program (the docs' frame snippet), from
# Python's ctypes (against `sweepskin pose`), and on the GPU in a context the test makes.
sweepskin_add_test(capi_tests THREADS capi_test.cpp)
target_link_libraries(capi_tests PRIVATE sweepskin::c sweepskin::runtime sweepskin::gltf
                      sweepskin_test_support Threads::Threads)
# A .glb carrying the baked sweep (RiggedFigure, baked with -o .glb; the gltf_sweep fuzz corpus).
target_compile_definitions(capi_tests PRIVATE SWEEPSKIN_EXPECTED_VERSION="${PROJECT_VERSION}"
  SWEEPSKIN_SWEEP_GLB="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/gltf_sweep/RiggedFigure.sweep.glb")
if(SWEEPSKIN_TSAN)
  return()
endif()

# Allocations counted through the allocator hook and a replaced operator new (its own program).
sweepskin_add_test(capi_allocation_tests allocation_test.cpp)
target_link_libraries(capi_allocation_tests PRIVATE sweepskin::c)

# The README's C snippet of a whole frame ("Integrating into an engine"), compiled as C99 with
# pedantic errors into a C program that runs it and checks its vertices.
enable_language(C)
sweepskin_readme_snippet(example c-api-example c)
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/c_api_example.h"
     CONTENT "/* Extracted from README.md by tests/capi/CMakeLists.txt. */\n@example@\n" @ONLY)
add_executable(capi_c99_test c99_test.c)
target_include_directories(capi_c99_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(capi_c99_test PRIVATE sweepskin::c m)
set_target_properties(capi_c99_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                               C_EXTENSIONS OFF)
target_compile_options(capi_c99_test PRIVATE -pedantic -Wall -Wextra -Werror)
if(SWEEPSKIN_SANITIZE)
  target_compile_options(capi_c99_test PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(capi_c99_test PRIVATE -fsanitize=address,undefined)
endif()
add_test(NAME CApi.C99 COMMAND capi_c99_test "${SWEEPSKIN_TEST_DATA}/RiggedFigure.v3.sweep")

# Python's ctypes poses a clip and compares it with `sweepskin pose`. Under ASan the Python
# process needs the sanitizer's runtime first (LD_PRELOAD), and its leaks are Python's own.
if(TARGET sweepskin)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME CApi.Python
    COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/test_capi.py"
            "$<TARGET_FILE:sweepskin_c>" "$<TARGET_FILE:sweepskin>"
            "${SWEEPSKIN_TEST_DATA}/RiggedFigure.v3.sweep")
  set_tests_properties(CApi.Python PROPERTIES TIMEOUT 300)
  if(SWEEPSKIN_SANITIZE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    set_property(TEST CApi.Python PROPERTY ENVIRONMENT "LD_PRELOAD=${libasan}"
                                                       "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

if(SWEEPSKIN_BUILD_GPU)
  sweepskin_add_test(capi_gpu_tests gpu_test.cpp ${SWEEPSKIN_GL_TEST_ENVIRONMENT})
  target_link_libraries(capi_gpu_tests PRIVATE sweepskin::c sweepskin_gl_test_support
                        PkgConfig::EPOXY)
endif()
