add_library(droplet_scenes scene.cpp)
target_include_directories(droplet_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(droplet_scenes PUBLIC Eigen3::Eigen PRIVATE droplet_flags yaml-cpp)
