add_library(droplet_output output.cpp)
target_include_directories(droplet_output PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_output PUBLIC droplet_engine droplet_scenes PRIVATE droplet_flags)

add_executable(droplet main.cpp)
target_link_libraries(droplet PRIVATE droplet_output droplet_scenes droplet_engine droplet_flags CLI11::CLI11)
