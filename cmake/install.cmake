# The installed package: the libraries, their public headers (never runtime/internal) and a CMake
# package config, so that an application finds them with
#   find_package(sweepskin 0.2 CONFIG REQUIRED COMPONENTS runtime gltf gpu baker c)
# and links sweepskin::runtime, ::gltf, ::gpu, ::render, ::baker and ::c (the C API). Runs when
# the top directory is done (cmake_language DEFER), so every library is defined by then.
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

function(sweepskin_install_package)
  get_property(libraries GLOBAL PROPERTY SWEEPSKIN_LIBRARIES)
  if(TARGET sweepskin_c)
    # The C API (capi/) keeps its header in its own include folder.
    get_target_property(capi_dir sweepskin_c SOURCE_DIR)
    file(GLOB capi_headers CONFIGURE_DEPENDS "${capi_dir}/include/sweepskin/*.h")
    target_sources(sweepskin_c PUBLIC FILE_SET HEADERS BASE_DIRS "${capi_dir}/include"
                   FILES ${capi_headers})
    set_target_properties(sweepskin_c PROPERTIES EXPORT_NAME c INSTALL_RPATH "$ORIGIN")
    list(APPEND libraries sweepskin_c)
  endif()
  # Each component, and the others its users link with it (sweepskin::NAME or sweepskin_NAME;
  # a static library's private ones as $<LINK_ONLY:...>).
  set(components)
  set(SWEEPSKIN_PACKAGE_NEEDS)
  foreach(library IN LISTS libraries)
    get_target_property(name ${library} EXPORT_NAME)
    list(APPEND components ${name})
    get_target_property(links ${library} INTERFACE_LINK_LIBRARIES)
    set(needs)
    foreach(link IN LISTS links)
      if(link MATCHES "^(\\$<LINK_ONLY:)?sweepskin(::|_)([a-z]+)>?$")
        list(APPEND needs ${CMAKE_MATCH_3})
      endif()
    endforeach()
    string(APPEND SWEEPSKIN_PACKAGE_NEEDS "set(_sweepskin_needs_${name} ${needs})\n")
  endforeach()
  install(TARGETS ${libraries} EXPORT sweepskin-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/sweepskin)
  install(EXPORT sweepskin-targets NAMESPACE sweepskin:: DESTINATION ${package_dir})

  # What the package config finds for the components: what public headers include (glm), and
  # for static libraries what they link privately, which the application's link then needs.
  set(SWEEPSKIN_PACKAGE_COMPONENTS ${components})
  get_target_property(type sweepskin_runtime TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    set(SWEEPSKIN_PACKAGE_STATIC TRUE)
  else()
    set(SWEEPSKIN_PACKAGE_STATIC FALSE)
  endif()
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sweepskin-config.cmake.in
    ${PROJECT_BINARY_DIR}/sweepskin-config.cmake INSTALL_DESTINATION ${package_dir})
  # 0.x: a minor version may break the API, so only the same 0.MINOR is compatible.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sweepskin-config-version.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sweepskin-config.cmake
                ${PROJECT_BINARY_DIR}/sweepskin-config-version.cmake
                # Debian 12's own OpenSubdiv config is broken (FindOpenSubdiv.cmake says how).
                ${PROJECT_SOURCE_DIR}/cmake/FindOpenSubdiv.cmake
          DESTINATION ${package_dir})
endfunction()

cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL sweepskin_install_package)
