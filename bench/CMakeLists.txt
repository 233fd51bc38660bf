# Benchmarks (Google Benchmark). Run e.g. build/release/bench/bench_contact --benchmark_min_time=0.2
find_package(benchmark REQUIRED)

add_executable(bench_contact bench_contact.cpp)
target_link_libraries(bench_contact PRIVATE droplet_collision droplet_flags benchmark::benchmark)

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE droplet_engine droplet_flags benchmark::benchmark)
# bench_contact reads the committed meshes (meshes/cad_part.stl, meshes/grooved_plate.obj).
target_compile_definitions(bench_contact PRIVATE DROPLET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_vapour bench_vapour.cpp)
target_link_libraries(bench_vapour PRIVATE droplet_engine droplet_flags benchmark::benchmark)
