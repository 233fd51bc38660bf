# References the simulation is checked against, not part of it.
add_library(droplet_young_laplace young_laplace.cpp)
target_include_directories(droplet_young_laplace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_young_laplace PRIVATE droplet_flags)

add_executable(young_laplace young_laplace_main.cpp)
target_link_libraries(young_laplace PRIVATE droplet_young_laplace droplet_flags CLI11::CLI11)

add_library(droplet_rayleigh rayleigh_mode2.cpp)
target_include_directories(droplet_rayleigh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_rayleigh PUBLIC droplet_setup PRIVATE droplet_flags)

add_executable(rayleigh_mode2 rayleigh_mode2_main.cpp)
target_link_libraries(rayleigh_mode2 PRIVATE droplet_rayleigh droplet_flags CLI11::CLI11)

add_library(droplet_stokes stokes_first.cpp)
target_include_directories(droplet_stokes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_stokes PUBLIC droplet_setup PRIVATE droplet_flags)

add_executable(stokes_first stokes_first_main.cpp)
target_link_libraries(stokes_first PRIVATE droplet_stokes droplet_flags CLI11::CLI11)

add_executable(wall_tank wall_tank_main.cpp)
target_link_libraries(wall_tank PRIVATE droplet_setup droplet_flags CLI11::CLI11)

add_library(droplet_wet_bulb wet_bulb.cpp)
target_include_directories(droplet_wet_bulb PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_wet_bulb PUBLIC droplet_engine PRIVATE droplet_flags)

add_executable(wet_bulb wet_bulb_main.cpp)
target_link_libraries(wet_bulb PRIVATE droplet_wet_bulb droplet_flags CLI11::CLI11)
