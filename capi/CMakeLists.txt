# sweepskin::c — the C API (include/sweepskin/sweepskin.h, C99): libsweepskin_c.so over the
# static libraries, whose symbols stay inside it; it exports the header's functions only.
add_library(sweepskin_c SHARED src/core.cpp src/asset.cpp src/instance.cpp src/gpu.cpp)
add_library(sweepskin::c ALIAS sweepskin_c)
target_include_directories(sweepskin_c PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
set_target_properties(sweepskin_c PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_compile_definitions(sweepskin_c PRIVATE SWEEPSKIN_C_VERSION="${PROJECT_VERSION}")
target_link_libraries(sweepskin_c PRIVATE sweepskin::runtime sweepskin::gltf)
if(SWEEPSKIN_BUILD_GPU)
  target_link_libraries(sweepskin_c PRIVATE sweepskin::gpu)
  target_compile_definitions(sweepskin_c PRIVATE SWEEPSKIN_C_GPU=1)
endif()
target_link_options(sweepskin_c PRIVATE -Wl,--exclude-libs,ALL)
sweepskin_target_defaults(sweepskin_c)
