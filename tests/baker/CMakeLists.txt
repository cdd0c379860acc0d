sweepskin_add_test(baker_tests bake_test.cpp lattice_fit_test.cpp scan_test.cpp twist_profile_test.cpp)
target_link_libraries(baker_tests PRIVATE sweepskin::baker sweepskin::gltf sweepskin_test_support
                      sweepskin_scan_support)
# twist_profile_test and lattice_fit_test reach the baker's stage headers (baker/src).
target_include_directories(baker_tests PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)

# The lattice trial behind scripts/lattice_curve.sh: a program, not a test.
add_executable(lattice_curve lattice_curve.cpp)
target_link_libraries(lattice_curve PRIVATE sweepskin::baker sweepskin::gltf)
sweepskin_target_defaults(lattice_curve)
