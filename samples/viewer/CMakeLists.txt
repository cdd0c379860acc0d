# sweepskin-viewer: a GLFW window over the libraries only — the runtime's Character, the glTF and
# .sweep loaders, and sweepskin::render's DeformedCharacter and CharacterDrawing — so it draws
# exactly what `sweepskin render` draws.
add_executable(sweepskin-viewer main.cpp)
target_link_libraries(sweepskin-viewer PRIVATE sweepskin::render sweepskin::gltf CLI11::CLI11 glfw
                                               PkgConfig::EPOXY)
sweepskin_target_defaults(sweepskin-viewer)
