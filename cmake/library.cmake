# sweepskin_library(TARGET NAME HEADERS include_dir): what every library an application links
# shares. Static or shared as BUILD_SHARED_LIBS says; compiled with hidden visibility, so a shared
# one exports only what its SWEEPSKIN_<NAME>_API macro marks (sweepskin/export.h); known to users
# as sweepskin::NAME; its public headers every header under include_dir/sweepskin, installed
# with it. Applies sweepskin_target_defaults (warnings.cmake).
include_guard(GLOBAL)

function(sweepskin_library target name)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "" "HEADERS" "")
  add_library(sweepskin::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${name}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    # 0.x: every minor version may change the ABI.
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    # Installed shared libraries find each other beside themselves.
    INSTALL_RPATH "$ORIGIN")
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    target_compile_definitions(${target} PUBLIC SWEEPSKIN_STATIC)
  endif()
  target_compile_features(${target} PUBLIC cxx_std_17)
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS "${ARG_HEADERS}/sweepskin/*.h")
  target_sources(${target} PUBLIC FILE_SET HEADERS BASE_DIRS "${ARG_HEADERS}" FILES ${headers})
  sweepskin_target_defaults(${target})
  set_property(GLOBAL APPEND PROPERTY SWEEPSKIN_LIBRARIES ${target})
endfunction()
