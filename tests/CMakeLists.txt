include(GoogleTest)

# One test executable per module; `droplet_test(NAME LIBS...)` builds tests/NAME.cpp.
function(droplet_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} droplet_flags GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    DROPLET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DROPLET_BINARY="$<TARGET_FILE:droplet>")
  # Passive OpenMP waiting: ctest -j2 runs two multithreaded tests on two cores, and spinning
  # workers of one test would steal the cores of the other (25x slower, measured).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
endfunction()

droplet_test(test_collision droplet_collision)
droplet_test(test_mesh_io droplet_collision)
droplet_test(test_scene droplet_scenes)
droplet_test(test_kernel droplet_engine)
droplet_test(test_sph droplet_engine)
droplet_test(test_time_step droplet_engine)
droplet_test(test_dfsph droplet_setup)
droplet_test(test_neighbour_grid droplet_engine)
droplet_test(test_hirayama_heat droplet_engine)
droplet_test(test_vapour_field droplet_engine)
droplet_test(test_evaporation droplet_engine)
droplet_test(test_physical_heat droplet_engine)
droplet_test(test_abe_tension droplet_engine)
droplet_test(test_cohesion droplet_engine)
droplet_test(test_physical_tension droplet_setup droplet_rayleigh droplet_young_laplace)
droplet_test(test_sato_drag droplet_engine)
droplet_test(test_measure droplet_engine droplet_young_laplace)
droplet_test(test_simulation droplet_setup)
droplet_test(test_calibration droplet_setup)
droplet_test(test_diffusion_evaporation droplet_setup)
droplet_test(test_heat_physics droplet_setup)
droplet_test(test_sato_physics droplet_setup)
droplet_test(test_cli droplet_app)
droplet_test(test_frame_io droplet_io)
droplet_test(test_output_folder droplet_io)
droplet_test(test_cli_output droplet_app)
add_dependencies(test_cli_output droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_checkpoint droplet_app)
droplet_test(test_cli_resume droplet_app)
add_dependencies(test_cli_resume droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_cli_guards droplet_app)
add_dependencies(test_cli_guards droplet)  # runs the real executable (DROPLET_BINARY)
add_dependencies(test_cli droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_render droplet_render)
droplet_test(test_cli_render droplet_app)
add_dependencies(test_cli_render droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_cli_inspect droplet_app)
add_dependencies(test_cli_inspect droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_contact_physics droplet_setup)
droplet_test(test_cli_bench nlohmann_json::nlohmann_json)
add_dependencies(test_cli_bench droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_young_laplace droplet_young_laplace)
droplet_test(test_stokes_first droplet_stokes)
droplet_test(test_wet_bulb droplet_wet_bulb)
droplet_test(test_export droplet_app)
add_dependencies(test_export droplet)  # runs the real executable (DROPLET_BINARY)
droplet_test(test_sweep droplet_app)
add_dependencies(test_sweep droplet)  # runs the real executable (DROPLET_BINARY)

# VTK itself reads the frames and the exports (python3-vtk9, Debian's interpreter: the module is
# installed for /usr/bin/python3); skipped, with a message, where it is not installed.
find_program(DROPLET_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(DROPLET_DEBIAN_PYTHON)
  add_test(NAME VtkReadsFrames
           COMMAND ${DROPLET_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/tests/test_vtk_frames.py $<TARGET_FILE:droplet>)
  set_tests_properties(VtkReadsFrames PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                       ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
endif()

# Every mutant of tests/mutants.txt still applies (its fragment occurs exactly once): an edit
# of a line the list targets shows here at once, not only when scripts/mutate.sh runs. Fix: bring
# the mutant's `from` (and `to`) in line with the new code (docs/testing.md).
add_test(NAME MutantList.EveryMutantApplies COMMAND ${PROJECT_SOURCE_DIR}/scripts/mutate.sh --check)

# No function over 120 lines in engine/, collision/ and scenes/ (issue 20): the script lists the
# ones that are, longest first, and fails on any. The second test shows it finds long ones.
add_test(NAME CodeShape.NoFunctionOver120Lines
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/long-functions.py --max 120 engine collision scenes
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME CodeShape.LongFunctionsAreFound
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/long-functions.py --max 120 tests/data/long_function.cpp
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(CodeShape.LongFunctionsAreFound PROPERTIES
                     PASS_REGULAR_EXPRESSION "  130  tests/data/long_function.cpp:8  made_long"
                     FAIL_REGULAR_EXPRESSION "short_one|member")

# The Python module (python/): pytest runs tests/python with the module and the executable of
# this build (DROPLET_BUILD_PYTHON; python3-pytest and python3-numpy).
if(DROPLET_BUILD_PYTHON)
  add_test(NAME PythonModule
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(PythonModule PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DROPLET_BINARY=$<TARGET_FILE:droplet>;OMP_WAIT_POLICY=PASSIVE;PYTHONDONTWRITEBYTECODE=1")
endif()
