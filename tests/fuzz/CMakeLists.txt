# The fuzz targets (tests/fuzz/fuzz_target.h). With SWEEPSKIN_FUZZ (clang) each is a libFuzzer
# program fuzz_<what> that scripts/fuzz.sh runs; in every other build each is a replay program
# fuzz_<what>_replay that a CTest test runs on its corpus (corpus/<what>/, the project's own
# inputs), its regression inputs (regressions/<what>/: each finding, once fixed) and the
# fixtures of its format in tests/data, so the normal suite keeps every finding fixed.
set(corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
set(regressions "${CMAKE_CURRENT_SOURCE_DIR}/regressions")

# sweepskin_add_fuzz_target(WHAT SOURCES ... LIBRARIES ... [DEFINITIONS ...] [INCLUDES ...]
#                           [SEEDS fixture...])
function(sweepskin_add_fuzz_target what)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "SOURCES;LIBRARIES;DEFINITIONS;INCLUDES;SEEDS")
  set(sources ${ARG_SOURCES} input_file.cpp)
  if(SWEEPSKIN_FUZZ)
    set(name fuzz_${what})
  else()
    set(name fuzz_${what}_replay)
    list(APPEND sources replay.cpp)
  endif()
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${ARG_INCLUDES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  sweepskin_target_defaults(${name})
  if(SWEEPSKIN_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    # What scripts/fuzz.sh seeds the target with besides its corpus folder.
    string(REPLACE ";" "\n" seed_lines "${ARG_SEEDS}")
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/${name}.seeds" "${seed_lines}\n")
    return()
  endif()
  set(inputs "${corpus}/${what}")
  if(EXISTS "${regressions}/${what}")
    list(APPEND inputs "${regressions}/${what}")
  endif()
  add_test(NAME Fuzz.Replay.${what} COMMAND ${name} ${inputs} ${ARG_SEEDS})
endfunction()

set(data "${PROJECT_SOURCE_DIR}/tests/data")
sweepskin_add_fuzz_target(asset SOURCES fuzz_asset.cpp LIBRARIES sweepskin::runtime
                          SEEDS "${data}/RiggedFigure.v3.sweep")
sweepskin_add_fuzz_target(gltf SOURCES fuzz_gltf.cpp LIBRARIES sweepskin::gltf
                          SEEDS "${data}/RiggedSimple.glb" "${data}/SimpleSkin.gltf")
# The C API's load from memory, either kind of file.
sweepskin_add_fuzz_target(c_load SOURCES fuzz_c_load.cpp LIBRARIES sweepskin::c
                          SEEDS "${data}/RiggedFigure.v3.sweep" "${data}/RiggedSimple.glb"
                                "${corpus}/gltf_sweep/RiggedFigure.sweep.glb")
# The glTF carrying the sweep; its corpus is RiggedFigure.glb baked with -o .glb.
sweepskin_add_fuzz_target(gltf_sweep SOURCES fuzz_gltf_sweep.cpp LIBRARIES sweepskin::gltf)
foreach(format obj ply off)
  sweepskin_add_fuzz_target(${format} SOURCES fuzz_scan.cpp LIBRARIES sweepskin::baker
                            DEFINITIONS SWEEPSKIN_FUZZ_EXTENSION=".${format}")
endforeach()
sweepskin_add_fuzz_target(rig SOURCES fuzz_rig.cpp LIBRARIES sweepskin::baker)
# The pose file's reader is the tool's; its one source is compiled in (the tool's library pulls
# in the renderer).
sweepskin_add_fuzz_target(pose SOURCES fuzz_pose.cpp ${PROJECT_SOURCE_DIR}/tools/sweepskin/rotate_option.cpp
                          ${PROJECT_SOURCE_DIR}/tools/sweepskin/numbers.cpp
                          LIBRARIES sweepskin::runtime CLI11::CLI11 nlohmann_json::nlohmann_json
                          INCLUDES ${PROJECT_SOURCE_DIR}/tools/sweepskin)
