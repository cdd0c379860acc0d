# Mesh quality measures (volume, cross-sections, self-intersections, normal jumps): a library so
# the tests can check them on synthetic geometry.
add_library(sweepskin_quality STATIC quality.cpp)
target_include_directories(sweepskin_quality PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sweepskin_quality PUBLIC sweepskin::runtime)
sweepskin_target_defaults(sweepskin_quality)

if(NOT SWEEPSKIN_BUILD_GPU)
  message(FATAL_ERROR "The sweepskin tool renders through sweepskin::render and deforms through "
                      "sweepskin::gpu (render, pose --backend gpu): configure with "
                      "SWEEPSKIN_BUILD_GPU=ON.")
endif()
# What the commands and the viewer share: opening a character, posing it with the command-line
# options on either backend and the ranges of their numbers, drawing it, atomic output files.
add_library(sweepskin_cli STATIC character_file.cpp numbers.cpp posed_character.cpp
                          rotate_option.cpp)
target_include_directories(sweepskin_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sweepskin_cli PUBLIC sweepskin::gltf sweepskin::gpu sweepskin::render CLI11::CLI11
                                    PRIVATE nlohmann_json::nlohmann_json)
sweepskin_target_defaults(sweepskin_cli)

add_executable(sweepskin main.cpp bake_command.cpp export_command.cpp inspect_command.cpp
               pose_command.cpp quality_command.cpp render_command.cpp rig_command.cpp
               scan_file.cpp)
target_link_libraries(sweepskin PRIVATE sweepskin_cli sweepskin::baker sweepskin_quality
                                        nlohmann_json::nlohmann_json)
sweepskin_target_defaults(sweepskin)
