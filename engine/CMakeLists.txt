add_library(droplet_engine
  particles.cpp
  neighbour_grid.cpp
  wall_boundary.cpp
  sph.cpp
  time_step.cpp
  dfsph.cpp
  abe_tension.cpp
  cohesion.cpp
  physical_tension.cpp
  sato_drag.cpp
  hirayama_heat.cpp
  vapour_field.cpp
  evaporation.cpp
  evaporation_reference.cpp
  physical_heat.cpp
  diffusion_evaporation.cpp
  seeding.cpp
  measure.cpp
  simulation.cpp
)
target_include_directories(droplet_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_engine
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX droplet_collision
  PRIVATE droplet_flags)
