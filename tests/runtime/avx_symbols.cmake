# Fails unless the object of section_blend_avx.cpp, among the runtime's OBJECTS ("|"-separated),
# defines nothing with external linkage but its entry points (named *_avx). It is built with
# -mavx: an inline function emitted there (a std:: or glm template, say) could be the copy the linker keeps for
# the SSE2 code too, which would then fault on a CPU without AVX.
string(REPLACE "|" ";" objects "${OBJECTS}")
foreach(object IN LISTS objects)
  if(object MATCHES "section_blend_avx")
    set(avx "${object}")
  endif()
endforeach()
if(NOT avx)
  message(FATAL_ERROR "no object of section_blend_avx.cpp among ${OBJECTS}")
endif()
execute_process(COMMAND "${NM}" --defined-only --extern-only "${avx}"
                OUTPUT_VARIABLE symbols RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${NM} could not read ${avx}")
endif()
# Code only (nm's T and W): data such as a sanitizer build's DW.ref.__gxx_personality_v0 is no
# instruction set's.
string(REGEX MATCHALL "[^\n]* [TW] [^\n]*" code "${symbols}")
# The entry points: sweepskin::detail::*_avx functions (mangled), defined here (T), not weak.
list(FILTER code EXCLUDE REGEX " T _ZN9sweepskin6detail[0-9]+[a-z_]+_avxE")
if(code)
  list(JOIN code "\n" listed)
  message(FATAL_ERROR "section_blend_avx.cpp defines more than its entry points:\n${listed}")
endif()
