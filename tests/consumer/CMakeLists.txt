# Applications on the libraries, built afresh by ctest the three ways an engine takes them
# (label "consumer"; consume.cmake, project/): from this build installed into a prefix with
# find_package, and from this source tree with add_subdirectory and with FetchContent, which
# compile only the libraries the program links. Each loads a baked asset and deforms a frame.
set(ways subdirectory fetchcontent)
if(SWEEPSKIN_SANITIZE)
  # The in-tree ways would compile their libraries once more without the sanitizers, checking
  # nothing the release build does not: the sanitizer build runs the installed way only.
  set(ways)
endif()
if(SWEEPSKIN_INSTALL)
  list(PREPEND ways package)
endif()
set(build_type "${CMAKE_BUILD_TYPE}")
if(NOT build_type)
  set(build_type Release)
endif()
set(data "${SWEEPSKIN_TEST_DATA}")
foreach(way IN LISTS ways)
  # The installed package's program uses every component, the C API's where it is built (a
  # generator expression: capi/ may come after tests/).
  set(c_api 0)
  if(way STREQUAL "package")
    set(c_api $<TARGET_EXISTS:sweepskin_c>)
  endif()
  add_test(NAME Consumer.${way}
    COMMAND "${CMAKE_COMMAND}" -DWAY=${way} "-DSOURCE=${PROJECT_SOURCE_DIR}"
            "-DBUILD=${PROJECT_BINARY_DIR}" "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/${way}"
            "-DGENERATOR=${CMAKE_GENERATOR}" "-DCXX=${CMAKE_CXX_COMPILER}"
            "-DBUILD_TYPE=${build_type}" "-DSHARED=${BUILD_SHARED_LIBS}" "-DC_API=${c_api}"
            "-DASSET=${data}/RiggedFigure.v3.sweep" "-DSOURCE_GLB=${data}/RiggedFigure.glb"
            # The GPU frame preloads Mesa's driver, as the drawing tests do (tests/CMakeLists.txt).
            "-DPRELOAD=${SWEEPSKIN_MESA_DRIVER}" -P "${CMAKE_CURRENT_SOURCE_DIR}/consume.cmake")
  set_tests_properties(Consumer.${way} PROPERTIES LABELS consumer TIMEOUT 600 PROCESSORS 2)
endforeach()

# Each shared library (all with BUILD_SHARED_LIBS, the C API's always) exports sweepskin's API
# only, hidden visibility keeping the rest inside.
get_property(libraries GLOBAL PROPERTY SWEEPSKIN_LIBRARIES)
if(TARGET sweepskin_c)
  list(APPEND libraries sweepskin_c)
endif()
foreach(library IN LISTS libraries)
  get_target_property(type ${library} TYPE)
  if(type STREQUAL "SHARED_LIBRARY")
    add_test(NAME Package.Exports.${library}
             COMMAND "${CMAKE_COMMAND}" "-DNM=${CMAKE_NM}" "-DLIBRARY=$<TARGET_FILE:${library}>"
                     -P "${CMAKE_CURRENT_SOURCE_DIR}/exports.cmake")
    set_tests_properties(Package.Exports.${library} PROPERTIES LABELS consumer)
  endif()
endforeach()
