cmake_minimum_required(VERSION 3.25)
project(sweepskin VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The static libraries also link into shared ones (the C API's libsweepskin_c.so).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SWEEPSKIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# ThreadSanitizer cannot share a process with AddressSanitizer, so it is a build of its own; it
# builds the libraries and the tests labelled "threads" only (tests/CMakeLists.txt).
option(SWEEPSKIN_TSAN "Build with ThreadSanitizer: the libraries and the threaded tests only" OFF)
if(SWEEPSKIN_SANITIZE AND SWEEPSKIN_TSAN)
  message(FATAL_ERROR "SWEEPSKIN_SANITIZE and SWEEPSKIN_TSAN exclude each other: configure a "
                      "separate build folder for each.")
endif()
# libFuzzer needs clang; the fuzz build (scripts/fuzz.sh, build-fuzz) holds the libraries and the
# fuzz targets (tests/fuzz) only, under AddressSanitizer and UndefinedBehaviorSanitizer, with the
# asset's CRC check off so that mutations reach its section parsers.
option(SWEEPSKIN_FUZZ "Build the libFuzzer targets (clang): the libraries and tests/fuzz only" OFF)
if(SWEEPSKIN_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SWEEPSKIN_FUZZ needs clang (CXX=clang++), which has libFuzzer.")
endif()
if(SWEEPSKIN_FUZZ AND (SWEEPSKIN_SANITIZE OR SWEEPSKIN_TSAN))
  message(FATAL_ERROR "SWEEPSKIN_FUZZ sanitizes by itself: configure it in a folder of its own.")
endif()
# The libraries follow BUILD_SHARED_LIBS (static by default). As a subproject (add_subdirectory,
# FetchContent) only they build unless asked: the rest defaults on at top level only.
option(SWEEPSKIN_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(SWEEPSKIN_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SWEEPSKIN_BUILD_TOOLS "Build the sweepskin command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(SWEEPSKIN_BUILD_SAMPLES "Build the samples (the GLFW viewer, the engine loop)"
       ${PROJECT_IS_TOP_LEVEL})
option(SWEEPSKIN_BUILD_GPU "Build the GL 4.3 compute backend and the renderer (libepoxy, EGL)" ON)
option(SWEEPSKIN_INSTALL "Install the libraries, their headers and the CMake package"
       ${PROJECT_IS_TOP_LEVEL})

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(cmake/warnings.cmake)
include(cmake/library.cmake)
include(cmake/embed_shaders.cmake)
if(SWEEPSKIN_INSTALL)
  include(cmake/install.cmake)
endif()

# Every dependency is a Debian 12 package; nothing is downloaded at configure time.
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)          # KHR_draco_mesh_compression
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSubdiv 3.5 REQUIRED MODULE)  # cmake/FindOpenSubdiv.cmake
if(SWEEPSKIN_BUILD_GPU)
  # libepoxy resolves the GL entry points of whatever context is current; EGL (headers and
  # loader) gives the headless context the tests and tools run in.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
  # osdGPU evaluates the displacement lattices in GL compute (found with OpenSubdiv above).
  if(NOT TARGET OpenSubdiv::osdGPU)
    message(FATAL_ERROR "SWEEPSKIN_BUILD_GPU needs OpenSubdiv's osdGPU library (libosd-dev).")
  endif()
  # stb_image_write (PNG pictures) and stb_easy_font (text) from libstb-dev, header-only.
  find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
endif()

add_subdirectory(runtime)
if(SWEEPSKIN_BUILD_GPU)
  add_subdirectory(render)
endif()
add_subdirectory(baker)
add_subdirectory(capi)
# The command-line options of the tool and the viewer, and of the pose file's fuzz target.
if(SWEEPSKIN_BUILD_TOOLS OR SWEEPSKIN_BUILD_SAMPLES OR SWEEPSKIN_BUILD_TESTS OR SWEEPSKIN_FUZZ)
  find_package(CLI11 REQUIRED)
endif()
# No threads of ours in the tool or the viewer, so the ThreadSanitizer build leaves them out.
if(NOT SWEEPSKIN_TSAN AND NOT SWEEPSKIN_FUZZ)
  if(SWEEPSKIN_BUILD_TOOLS)
    add_subdirectory(tools/sweepskin)
  endif()
  if(SWEEPSKIN_BUILD_SAMPLES AND SWEEPSKIN_BUILD_GPU)
    find_package(glfw3 3.3 REQUIRED)  # the viewer's window
    add_subdirectory(samples/viewer)
    add_subdirectory(samples/engine_loop)
  endif()
endif()

if(SWEEPSKIN_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(SWEEPSKIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SWEEPSKIN_BUILD_BENCH AND NOT SWEEPSKIN_TSAN)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
