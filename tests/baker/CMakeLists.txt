sweepskin_add_test(baker_tests bake_test.cpp scan_test.cpp)
target_link_libraries(baker_tests PRIVATE sweepskin::baker sweepskin::gltf sweepskin_test_support
                      sweepskin_scan_support)
