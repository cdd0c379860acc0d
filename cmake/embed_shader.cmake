# Turns one GLSL file into a C++ source defining `extern const char* const NAMESPACE::NAME`, so
# a library carries its shaders and never reads the source tree at run time. Run as
#   cmake -DINPUT=kernel.comp -DOUTPUT=kernel.cpp -DNAMESPACE=sweepskin::gpu::shaders
#         -DNAME=kKernelSource -P embed_shader.cmake
# (sweepskin_embed_shaders in embed_shaders.cmake does). The text goes into a raw string literal;
# the delimiter cannot occur in GLSL.
file(READ "${INPUT}" source)
file(RELATIVE_PATH file_name "${CMAKE_CURRENT_LIST_DIR}/.." "${INPUT}")
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${file_name} by cmake/embed_shader.cmake; do not edit.\n"
  "namespace ${NAMESPACE} {\n"
  "extern const char* const ${NAME};\n"
  "const char* const ${NAME} = R\"sweepskin_glsl(${source})sweepskin_glsl\";\n"
  "}  // namespace ${NAMESPACE}\n")
# Only touch the output when it changes, so an unchanged shader does not rebuild the library.
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
