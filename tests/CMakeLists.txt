# GoogleTest suite. Each test_*.cpp is one executable whose tests CTest discovers one by one.
include(GoogleTest)

function(uavplan_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE uavplan GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  # PRE_TEST: discovery runs when ctest runs, so a build never fails because a test binary
  # cannot start (e.g. the library is still half-written).
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 120)
endfunction()

uavplan_add_test(test_terrain)
uavplan_add_test(test_evaluator)
uavplan_add_test(test_dp)
uavplan_add_test(test_lattice_reference)
uavplan_add_test(test_cli)
uavplan_add_test(test_lattice)

target_compile_definitions(test_cli PRIVATE UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_cli uavplan_cli)

# GA and DPGA (issue 3). test_ga also tests the segment GA in src/planners/detail directly.
uavplan_add_test(test_ga)
uavplan_add_test(test_dpga)
# One contract every registered planner passes (solved / reproducible / budget / infeasible).
uavplan_add_test(test_planner_contract)
# Certified clearance and continuous refinement (issue 6).
uavplan_add_test(test_certified)
uavplan_add_test(test_refine)
target_include_directories(test_ga PRIVATE ${PROJECT_SOURCE_DIR}/src)

# Real terrain in, missions out (issue 5). The data folder is ../shared/data beside the clone;
# the tests skip with a message when it is missing.
uavplan_add_test(test_geo)
uavplan_add_test(test_export)
uavplan_add_test(test_threats)
# The best-first planner against the full DP, real terrain included.
uavplan_add_test(test_astar)
foreach(t test_geo test_export test_threats test_astar)
  target_compile_definitions(${t} PRIVATE UAVPLAN_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data"
                                          UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
  add_dependencies(${t} uavplan_cli)
endforeach()

# Experiments (issue 4): tiny runs of each experiment; figures only where matplotlib exists.
uavplan_add_test(test_experiment)
target_include_directories(test_experiment PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_experiment PRIVATE UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_experiment uavplan_cli)
