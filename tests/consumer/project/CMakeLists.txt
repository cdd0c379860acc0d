# An application of sweepskin as an engine takes it (tests/consumer/CMakeLists.txt builds it each
# way): SWEEPSKIN_CONSUMER_WAY "package" finds the installed package with every component;
# "subdirectory" and "fetchcontent" build the source tree SWEEPSKIN_SOURCE_DIR along, compiling
# only the libraries the program links (runtime, gpu). SWEEPSKIN_CONSUMER_C adds the C API.
cmake_minimum_required(VERSION 3.25)
project(sweepskin_consumer LANGUAGES CXX)

set(way "${SWEEPSKIN_CONSUMER_WAY}")
set(libraries sweepskin::runtime sweepskin::gpu)
if(way STREQUAL "package")
  set(components runtime gltf gpu baker)
  if(SWEEPSKIN_CONSUMER_C)
    list(APPEND components c)
  endif()
  find_package(sweepskin 0.2 CONFIG REQUIRED COMPONENTS ${components})
  list(APPEND libraries sweepskin::gltf sweepskin::baker)
elseif(way STREQUAL "subdirectory")
  add_subdirectory("${SWEEPSKIN_SOURCE_DIR}" sweepskin EXCLUDE_FROM_ALL)
elseif(way STREQUAL "fetchcontent")
  include(FetchContent)
  FetchContent_Declare(sweepskin SOURCE_DIR "${SWEEPSKIN_SOURCE_DIR}")
  # CMake 3.28's FetchContent_Declare(... EXCLUDE_FROM_ALL) with FetchContent_MakeAvailable, in
  # the form 3.25 has.
  FetchContent_GetProperties(sweepskin)
  if(NOT sweepskin_POPULATED)
    FetchContent_Populate(sweepskin)
    add_subdirectory("${sweepskin_SOURCE_DIR}" "${sweepskin_BINARY_DIR}" EXCLUDE_FROM_ALL)
  endif()
else()
  message(FATAL_ERROR "SWEEPSKIN_CONSUMER_WAY must be package, subdirectory or fetchcontent.")
endif()

add_executable(sweepskin_consumer consumer.cpp)
target_link_libraries(sweepskin_consumer PRIVATE ${libraries})
if(way STREQUAL "package")
  target_compile_definitions(sweepskin_consumer PRIVATE SWEEPSKIN_CONSUMER_ALL)
endif()
if(SWEEPSKIN_CONSUMER_C)
  enable_language(C)
  target_sources(sweepskin_consumer PRIVATE consumer_c.c)
  target_link_libraries(sweepskin_consumer PRIVATE sweepskin::c)
  target_compile_definitions(sweepskin_consumer PRIVATE SWEEPSKIN_CONSUMER_C)
endif()
