# Builds tests/consumer/project afresh one way and runs it (tests/consumer/CMakeLists.txt):
#   cmake -DWAY=package|subdirectory|fetchcontent -DSOURCE=DIR -DBUILD=DIR -DWORK=DIR
#         -DGENERATOR=G -DCXX=COMPILER -DBUILD_TYPE=T -DSHARED=ON|OFF -DC_API=ON|OFF
#         -DASSET=FILE.sweep -DSOURCE_GLB=FILE.glb [-DPRELOAD=LIBRARY] -P consume.cmake
# "package" first installs the sweepskin build BUILD into WORK/prefix. The program runs with
# LD_PRELOAD=PRELOAD where given.
file(REMOVE_RECURSE "${WORK}")
if(WAY STREQUAL "package")
  execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD}" --prefix "${WORK}/prefix"
                  OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
  set(sweepskin "-DCMAKE_PREFIX_PATH=${WORK}/prefix")
else()
  set(sweepskin "-DSWEEPSKIN_SOURCE_DIR=${SOURCE}")
endif()
execute_process(
  COMMAND "${CMAKE_COMMAND}" -S "${SOURCE}/tests/consumer/project" -B "${WORK}/build"
          -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
          "-DBUILD_SHARED_LIBS=${SHARED}" "-DSWEEPSKIN_CONSUMER_WAY=${WAY}"
          "-DSWEEPSKIN_CONSUMER_C=${C_API}" "${sweepskin}"
  COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${WORK}/build" COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND "${CMAKE_COMMAND}" -E env "LD_PRELOAD=${PRELOAD}"
                        "${WORK}/build/sweepskin_consumer" "${ASSET}" "${SOURCE_GLB}"
                COMMAND_ERROR_IS_FATAL ANY)
