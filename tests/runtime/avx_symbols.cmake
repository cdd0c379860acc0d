# Fails unless the object of section_blend_avx.cpp, among the runtime's OBJECTS ("|"-separated),
# defines nothing with external linkage but its two kernels. It is built with -mavx: an inline
# function emitted there (a std:: or glm template, say) could be the copy the linker keeps for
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
string(REGEX REPLACE "[^\n]*_pairs_avx[^\n]*\n?" "" others "${symbols}")
if(NOT others STREQUAL "")
  message(FATAL_ERROR "section_blend_avx.cpp defines more than its two kernels:\n${others}")
endif()
