# Fails unless the shared library LIBRARY exports only sweepskin's API: every function in its
# dynamic symbol table is in namespace sweepskin or named sweepskin_* (the C API), so the code of
# other projects compiled into it (tinygltf, Eigen's solvers) stays hidden with its internals.
#   cmake -DNM=nm -DLIBRARY=libsweepskin_NAME.so -P exports.cmake
execute_process(COMMAND "${NM}" -D --defined-only "${LIBRARY}" OUTPUT_VARIABLE table
                COMMAND_ERROR_IS_FATAL ANY)
# Mangled names (no brackets or semicolons in them): _ZN9sweepskin... and _ZNK9sweepskin....
string(REGEX MATCHALL "[0-9a-f]+ T [^\n]+" functions "${table}")
set(api 0)
set(others)
foreach(function IN LISTS functions)
  string(REGEX REPLACE "^[0-9a-f]+ T " "" name "${function}")
  if(name MATCHES "^(_ZNK?9sweepskin|sweepskin_)")
    math(EXPR api "${api} + 1")
  elseif(NOT name MATCHES "^_(init|fini)$")
    list(APPEND others "${name}")
  endif()
endforeach()
if(others OR api EQUAL 0)
  list(LENGTH others count)
  list(JOIN others "\n  " others)
  message(FATAL_ERROR "${LIBRARY} exports ${api} functions of sweepskin's API and ${count} "
                      "others:\n  ${others}")
endif()
message(STATUS "${LIBRARY}: ${api} functions, all sweepskin's")
