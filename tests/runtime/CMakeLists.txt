sweepskin_add_test(runtime_tests
  allocation_test.cpp
  asset_test.cpp
  clip_test.cpp
  closed_surface_test.cpp
  dual_quaternion_skinning_test.cpp
  lattice_test.cpp
  limb_test.cpp
  skeleton_test.cpp
  skinning_test.cpp
  sweep_deformer_test.cpp)
# The sweep deformer is tested on assets the baker makes from real and synthetic characters.
target_link_libraries(runtime_tests PRIVATE sweepskin::runtime sweepskin::baker sweepskin::gltf sweepskin_test_support
                                            Threads::Threads)
