# sweepskin-engine-loop: a crowd stepped headless at 60 Hz as a game's update steps it, on the CPU
# (a persistent worker pool over vertex ranges) or the GPU backend (one compute deformer per
# character into one shared GL buffer). The loop is a library so that its test and benchmark run
# exactly what the executable runs.
add_library(sweepskin_engine_loop STATIC engine_loop.cpp)
target_include_directories(sweepskin_engine_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sweepskin_engine_loop PUBLIC sweepskin::gpu
                                            PRIVATE sweepskin::gltf sweepskin::baker PkgConfig::EPOXY
                                                    Threads::Threads)
sweepskin_target_defaults(sweepskin_engine_loop)

add_executable(sweepskin-engine-loop main.cpp)
target_link_libraries(sweepskin-engine-loop PRIVATE sweepskin_engine_loop CLI11::CLI11)
target_compile_definitions(sweepskin-engine-loop PRIVATE
  SWEEPSKIN_SAMPLE_DATA="${PROJECT_SOURCE_DIR}/tests/data")
sweepskin_target_defaults(sweepskin-engine-loop)
