sweepskin_add_test(baker_tests bake_test.cpp scan_test.cpp twist_profile_test.cpp)
target_link_libraries(baker_tests PRIVATE sweepskin::baker sweepskin::gltf sweepskin_test_support
                      sweepskin_scan_support)
# twist_profile_test reaches the baker's stage headers (baker/src).
target_include_directories(baker_tests PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
