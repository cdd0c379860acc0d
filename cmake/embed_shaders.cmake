# sweepskin_embed_shaders(TARGET NAMESPACE namespace SHADERS file name [file name...]): compiles
# each file of shaders/ into TARGET as the string `namespace::name` (embed_shader.cmake). Each
# library passes its own namespace, so two libraries' strings never share a name; the library
# declares them in one of its own headers. A file given by its absolute path is embedded from
# there: GLSL shared with C++ (runtime/internal/sweepskin/internal/sweep_math.h).
include_guard(GLOBAL)

function(sweepskin_embed_shaders target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "NAMESPACE" "SHADERS")
  if(NOT ARG_NAMESPACE)
    message(FATAL_ERROR "sweepskin_embed_shaders(${target}): NAMESPACE is required.")
  endif()
  list(LENGTH ARG_SHADERS count)
  math(EXPR odd "${count} % 2")
  if(count EQUAL 0 OR odd)
    message(FATAL_ERROR "sweepskin_embed_shaders(${target}): SHADERS takes file and name pairs.")
  endif()
  set(shader_dir "${PROJECT_SOURCE_DIR}/shaders")
  set(script "${PROJECT_SOURCE_DIR}/cmake/embed_shader.cmake")
  set(shaders ${ARG_SHADERS})
  while(shaders)
    list(POP_FRONT shaders shader name)
    set(input "${shader_dir}/${shader}")
    if(IS_ABSOLUTE "${shader}")
      set(input "${shader}")
      get_filename_component(shader "${shader}" NAME)
    endif()
    string(REPLACE "." "_" stem "${shader}")
    set(output "${CMAKE_CURRENT_BINARY_DIR}/shaders/${stem}.cpp")
    add_custom_command(
      OUTPUT "${output}"
      COMMAND "${CMAKE_COMMAND}" -DINPUT=${input} -DOUTPUT=${output}
              -DNAMESPACE=${ARG_NAMESPACE} -DNAME=${name} -P "${script}"
      DEPENDS "${input}" "${script}"
      COMMENT "Embedding ${input}"
      VERBATIM)
    target_sources(${target} PRIVATE "${output}")
  endwhile()
endfunction()
