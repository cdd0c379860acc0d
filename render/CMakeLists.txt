# sweepskin::render — the presentation renderer of the tools and the viewer: sky, ground and
# shadow, the character lit and its overlays, text, offscreen pictures and PNG files (stb). It
# draws the character straight from sweepskin::gpu's output buffer, so it builds on that library
# (and shares its shader compile helpers through sweepskin_gpu_internal); its draw shaders
# (shaders/mesh.*, backdrop.*, text.*) are compiled into it as strings.
add_library(sweepskin_render src/character_drawing.cpp src/deformed_character.cpp src/renderer.cpp)
sweepskin_library(sweepskin_render render HEADERS include)
# Each shader file and the name of its string in sweepskin::render::shaders (src/shaders.h).
sweepskin_embed_shaders(sweepskin_render NAMESPACE sweepskin::render::shaders SHADERS
  mesh.vert kMeshVertex
  mesh.frag kMeshFragment
  backdrop.vert kBackdropVertex
  backdrop.frag kBackdropFragment
  text.vert kTextVertex
  text.frag kTextFragment)
target_include_directories(sweepskin_render PRIVATE src ${STB_INCLUDE_DIR})
target_link_libraries(sweepskin_render PUBLIC sweepskin::gpu
  PRIVATE $<BUILD_INTERFACE:sweepskin_gpu_internal> PkgConfig::EPOXY)
