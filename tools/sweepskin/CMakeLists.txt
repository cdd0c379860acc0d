# Mesh quality measures (volume, cross-sections, self-intersections, normal jumps): a library so
# the tests can check them on synthetic geometry.
add_library(sweepskin_quality STATIC quality.cpp)
target_include_directories(sweepskin_quality PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sweepskin_quality PUBLIC sweepskin::runtime)
sweepskin_target_defaults(sweepskin_quality)

add_executable(sweepskin main.cpp bake_command.cpp character_file.cpp export_command.cpp inspect_command.cpp output_file.cpp pose_command.cpp
               quality_command.cpp rig_command.cpp rotate_option.cpp scan_file.cpp)
target_link_libraries(sweepskin PRIVATE sweepskin::gltf sweepskin::baker sweepskin_quality CLI11::CLI11 nlohmann_json::nlohmann_json)
sweepskin_target_defaults(sweepskin)
