# sweepskin::gltf against small synthetic files built by the tests themselves (gltf_builder),
# plus the real characters in tests/data.
sweepskin_add_test(sweepskin_gltf_tests
  gltf_builder.cpp
  container_test.cpp
  hierarchy_test.cpp
  mesh_test.cpp
  skin_test.cpp
  clip_test.cpp
  morph_test.cpp
  sparse_test.cpp
  errors_test.cpp
  compression_test.cpp
  fixtures_test.cpp
  sweep_extension_test.cpp)
# Draco's and meshoptimizer's encoders make the compressed test files.
target_link_libraries(sweepskin_gltf_tests PRIVATE sweepskin::gltf nlohmann_json::nlohmann_json
  draco::draco meshoptimizer::meshoptimizer)
