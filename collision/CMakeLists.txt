add_library(droplet_collision
  triangle_mesh.cpp
  mesh_io.cpp
  child_process.cpp
  nearest_triangle.cpp
  fcl_backend.cpp
  bullet_backend.cpp
)
target_include_directories(droplet_collision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_collision
  PUBLIC Eigen3::Eigen
  PRIVATE droplet_flags fcl assimp::assimp PkgConfig::BULLET)
