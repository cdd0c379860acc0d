# The sweepskin CLI against three.js (tests/reference), run as separate processes.
sweepskin_add_test(reference_test reference_test.cpp FIXTURES_REQUIRED compressed_fixtures)
target_link_libraries(reference_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(reference_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference")
add_dependencies(reference_test sweepskin)

# Compressed copies of the fixtures pose and bake as their originals do.
sweepskin_add_test(compressed_test compressed_test.cpp FIXTURES_REQUIRED compressed_fixtures)
target_link_libraries(compressed_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(compressed_test PRIVATE SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>")
add_dependencies(compressed_test sweepskin)

# sweepskin export against the Khronos glTF validator (tests/reference/validate_gltf.mjs).
sweepskin_add_test(export_test export_test.cpp)
target_link_libraries(export_test PRIVATE sweepskin::gltf sweepskin_test_support)
target_compile_definitions(export_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference")
add_dependencies(export_test sweepskin)

# The mesh quality measures of sweepskin quality on synthetic geometry.
sweepskin_add_test(quality_test quality_test.cpp)
target_link_libraries(quality_test PRIVATE sweepskin_quality)

# sweepskin pose on baked assets: modes, shape controls, errors, .glb output.
sweepskin_add_test(pose_test pose_test.cpp)
target_link_libraries(pose_test PRIVATE sweepskin::runtime nlohmann_json::nlohmann_json glm::glm)
target_compile_definitions(pose_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference")
add_dependencies(pose_test sweepskin)

# Numbers in and out of the tool: refused option values, no non-finite number in any output.
sweepskin_add_test(numbers_test numbers_test.cpp)
target_link_libraries(numbers_test PRIVATE sweepskin_cli nlohmann_json::nlohmann_json)
target_compile_definitions(numbers_test PRIVATE SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>")
add_dependencies(numbers_test sweepskin)

# sweepskin render: picture sizes and contents, backends, frames, contact sheets, errors.
sweepskin_add_test(render_test render_test.cpp)
target_link_libraries(render_test PRIVATE sweepskin_scan_support)
target_compile_definitions(render_test PRIVATE SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_MESA_DRIVER="${SWEEPSKIN_MESA_DRIVER}")
target_include_directories(render_test PRIVATE ${STB_INCLUDE_DIR})
add_dependencies(render_test sweepskin)

# sweepskin rig and bake on scans (meshes, point clouds, rig files).
sweepskin_add_test(scan_command_test scan_command_test.cpp)
target_link_libraries(scan_command_test PRIVATE sweepskin_scan_support sweepskin::gltf
                      nlohmann_json::nlohmann_json)
target_compile_definitions(scan_command_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference")
add_dependencies(scan_command_test sweepskin)

# sweepskin quality on twisted synthetic limbs of 3, 5 and 8 rings per bone.
sweepskin_add_test(twist_test twist_test.cpp)
target_link_libraries(twist_test PRIVATE sweepskin_test_support sweepskin::baker
                      nlohmann_json::nlohmann_json)
target_compile_definitions(twist_test PRIVATE SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>")
add_dependencies(twist_test sweepskin)

# sweepskin bake IN.glb -o OUT.glb: OUT against the .sweep, three.js, the validator and gltfpack.
sweepskin_add_test(gltf_sweep_test gltf_sweep_test.cpp)
target_link_libraries(gltf_sweep_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(gltf_sweep_test PRIVATE
  SWEEPSKIN_BINARY="$<TARGET_FILE:sweepskin>"
  SWEEPSKIN_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference"
  SWEEPSKIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(gltf_sweep_test sweepskin)
