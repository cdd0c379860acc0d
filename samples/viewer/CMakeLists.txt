# sweepskin-viewer: a GLFW window over the renderer (sweepskin::render) and the command-line tool's
# posing code (tools/sweepskin: sweepskin_cli), so it draws exactly what `sweepskin render` draws.
add_executable(sweepskin-viewer main.cpp)
target_link_libraries(sweepskin-viewer PRIVATE sweepskin_cli sweepskin::render glfw PkgConfig::EPOXY)
sweepskin_target_defaults(sweepskin-viewer)
