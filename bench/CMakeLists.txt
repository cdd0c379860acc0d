# Benchmarks (Google Benchmark): per-frame costs, peers measured in the same run.
add_executable(sweepskin_bench skinning_bench.cpp sweep_bench.cpp)
target_link_libraries(sweepskin_bench PRIVATE sweepskin::gltf sweepskin::baker benchmark::benchmark)
# The engine loop's worker pool (frame_pool.h), which the crowd benchmarks use too.
target_include_directories(sweepskin_bench PRIVATE ${PROJECT_SOURCE_DIR}/samples/engine_loop)
if(SWEEPSKIN_BUILD_GPU)
  # The compute deformer timed with GL timer queries (skips at run time without a GL 4.3 context).
  target_sources(sweepskin_bench PRIVATE gpu_bench.cpp)
  target_link_libraries(sweepskin_bench PRIVATE sweepskin::gpu PkgConfig::EPOXY)
endif()
target_compile_definitions(sweepskin_bench PRIVATE SWEEPSKIN_BENCH_DATA="${CMAKE_SOURCE_DIR}/tests/data")
sweepskin_target_defaults(sweepskin_bench)
# The engine loop of samples/engine_loop, when the samples are built.
if(TARGET sweepskin_engine_loop)
  target_sources(sweepskin_bench PRIVATE engine_loop_bench.cpp)
  target_link_libraries(sweepskin_bench PRIVATE sweepskin_engine_loop)
endif()
# The tests' synthetic humanoid (nearly all limbs) when the tests are built.
if(TARGET sweepskin_test_support)
  target_link_libraries(sweepskin_bench PRIVATE sweepskin_test_support)
  target_compile_definitions(sweepskin_bench PRIVATE SWEEPSKIN_BENCH_SYNTHETIC)
endif()
