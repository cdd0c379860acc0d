# sweepskin::baker — offline: characters to `.sweep` assets. One source file per paper stage.
add_library(sweepskin_baker
  src/bake.cpp
  src/bind_mesh.cpp
  src/cross_section.cpp
  src/displacement.cpp
  src/ellipsoid_fit.cpp
  src/feature_points.cpp
  src/lattice_fit.cpp
  src/limb_joints.cpp
  src/mba.cpp
  src/reconstruction.cpp
  src/retarget.cpp
  src/rig_file.cpp
  src/scan_input.cpp
  src/scan_skeleton.cpp
  src/segment.cpp
  src/skeleton.cpp
  src/twist_profile.cpp)
sweepskin_library(sweepskin_baker baker HEADERS include)
target_include_directories(sweepskin_baker PRIVATE src)
# Eigen's sparse solvers fit the lattices (lattice_fit.cpp).
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(sweepskin_baker PUBLIC sweepskin::runtime PRIVATE sweepskin::gltf
                      nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader Eigen3::Eigen)
