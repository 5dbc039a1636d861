# GoogleTest suite. Each test_*.cpp is one executable whose tests CTest discovers one by one.
include(GoogleTest)

function(uavplan_add_test name)
  add_executable(${name} ${name}.cpp)
  # GDAL directly too: the geo tests write and read rasters themselves, and the library does not
  # link it (it opens libuavplan_gdal.so on first use).
  target_link_libraries(${name} PRIVATE uavplan GTest::gtest_main GDAL::GDAL)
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
# The plan and evaluation reports the CLI prints, and the one error-to-exit-code mapping.
uavplan_add_test(test_report)

target_compile_definitions(test_cli PRIVATE UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_cli uavplan_cli)

# GA and DPGA. test_ga also tests the segment GA in src/planners/detail directly.
uavplan_add_test(test_ga)
uavplan_add_test(test_dpga)
# One contract every registered planner passes (solved / reproducible / budget / infeasible).
uavplan_add_test(test_planner_contract)
# The OMPL benchmark log of the experiments, read back by a parser of OMPL's grammar.
uavplan_add_test(test_ompl_log)
# Every planner's paper-preset results against the stored ones, bit for bit (restructuring guard).
uavplan_add_test(test_stored_results)
target_compile_definitions(test_stored_results
  PRIVATE UAVPLAN_STORED_RESULTS="${CMAKE_CURRENT_SOURCE_DIR}/data/paper_results.json")
# Certified clearance and continuous refinement.
uavplan_add_test(test_certified)
uavplan_add_test(test_refine)
# Problem::build over a terrain the caller brings (a Terrain subclass written in the test).
uavplan_add_test(test_user_terrain)
target_include_directories(test_ga PRIVATE ${PROJECT_SOURCE_DIR}/src)

# Real terrain in, missions out, over the repository's own DEMs (data/dem, PROVENANCE.md there);
# a missing data folder fails the tests, it does not skip them.
uavplan_add_test(test_geo)
uavplan_add_test(test_export)
uavplan_add_test(test_threats)
# No silent weakening, errors in the user's own terms (lattice caps, boundary nodes, refinement
# angle margin, geo keys, GDAL's reasons, S/T off the raster, terrain.crs).
uavplan_add_test(test_weakening)
# The source DEM is the truth: an independent GDAL/OGR reader of exported missions.
uavplan_add_test(test_source_truth)
# The best-first planner against the full DP, real terrain included.
uavplan_add_test(test_astar)
# GDAL loaded on first use: not by the paper preset's plan; a missing module is a clear error.
uavplan_add_test(test_gdal_module)
# Every mission format of every planner's result on every DEM passes eval (boundary margins).
uavplan_add_test(test_mission_roundtrip)
# The path as flown (vehicle.flight): corner geometry, and the flown arcs over every DEM checked
# by an independent GDAL reader.
uavplan_add_test(test_flight)
# Vertical datums: exported altitudes against PROJ's own transformation, eval converts back.
uavplan_add_test(test_vertical_datum)
foreach(t test_geo test_export test_threats test_weakening test_source_truth test_astar
          test_gdal_module test_mission_roundtrip test_flight test_vertical_datum)
  target_compile_definitions(${t} PRIVATE UAVPLAN_DATA_DIR="${PROJECT_SOURCE_DIR}/data/dem"
                                          UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
  add_dependencies(${t} uavplan_cli)
endforeach()

# Experiments: tiny runs of each experiment; figures only where matplotlib exists.
uavplan_add_test(test_experiment)
target_include_directories(test_experiment PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_experiment PRIVATE UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_experiment uavplan_cli)

# The package as a user gets it: the build tree installed into a fresh prefix and a separate
# project built against it with find_package (tests/consumer); and uavplan added to a parent
# project with add_subdirectory (configured only).
if(UAVPLAN_INSTALL)
  add_test(NAME consumer_find_package
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -DCOMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                   "-DPYTHON=$<$<BOOL:${UAVPLAN_PYTHON}>:${Python3_EXECUTABLE}>"
                   -DPYTHON_SITE=${UAVPLAN_PYTHON_INSTALL_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)
endif()
add_test(NAME consumer_add_subdirectory
         COMMAND ${CMAKE_COMMAND} --fresh -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer/subproject
                 -B ${CMAKE_CURRENT_BINARY_DIR}/subproject -DUAVPLAN_SOURCE_DIR=${PROJECT_SOURCE_DIR})
# No library or CLI code casts to a concrete terrain: it asks Terrain's capabilities instead.
add_test(NAME no_terrain_casts
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/no_terrain_casts.cmake)
# Bounded resources and numbers that cannot overflow: memory estimates and the limit, count
# rules, finite terrain, exceptions out of parallel regions, JSON depth and range, CLI ranges.
uavplan_add_test(test_limits)
target_include_directories(test_limits PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_limits PRIVATE UAVPLAN_DATA_DIR="${PROJECT_SOURCE_DIR}/data/dem"
                                               UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_limits uavplan_cli)
# Hostile inputs, atomic outputs and interrupted experiments (docs/reliability.md).
uavplan_add_test(test_reliability)
target_compile_definitions(test_reliability PRIVATE
                           UAVPLAN_DATA_DIR="${PROJECT_SOURCE_DIR}/data/dem"
                           UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_reliability uavplan_cli)
# Batch planning: jobs as `plan` plans them, failures, resume; across MPI ranks when uavplan-mpi
# is built (docs/batch.md).
uavplan_add_test(test_batch)
target_compile_definitions(test_batch PRIVATE UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_batch uavplan_cli)
if(TARGET uavplan_mpi)
  target_compile_definitions(test_batch PRIVATE UAVPLAN_MPI_CLI="$<TARGET_FILE:uavplan_mpi>"
                                                UAVPLAN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_batch uavplan_mpi)
endif()
# Hostile files through the newer doors: mission readers, rasters naming other files, archives,
# symlinked and standard outputs (docs/reliability.md).
uavplan_add_test(test_hostile)
target_include_directories(test_hostile PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_hostile PRIVATE UAVPLAN_DATA_DIR="${PROJECT_SOURCE_DIR}/data/dem"
                                                UAVPLAN_CLI="$<TARGET_FILE:uavplan_cli>")
add_dependencies(test_hostile uavplan_cli)

# Style: the committed .clang-format holds for every C++ file, and no function body (outside the
# tests) grows past the size limit of scripts/function_sizes.py.
find_program(UAVPLAN_CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED)
add_test(NAME style.clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(style.clang_format PROPERTIES ENVIRONMENT "CLANG_FORMAT=${UAVPLAN_CLANG_FORMAT}")
add_test(NAME style.function_size
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function_sizes.py --max-lines 100)

# The include layers (docs/architecture.md): no include against core <- terrain <- geo <- model
# <- planners <- refine <- io <- experiment <- apps, no private header in a public one, no include
# cycle between components; and the check's self-test (bad trees fail with file, line, layers).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME include_layers
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_include_layers.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME include_layers_self_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_include_layers.py
                 --self-test)

# The repository stands alone (no reference to a folder beside the clone), its licence is stated
# the same way everywhere, its data match their provenance, and docs/problem.md states the
# constants and optima the code uses (tests/check_repository.py: files and the CLI only).
foreach(check outside-refs licence provenance)
  add_test(NAME repository.${check}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_repository.py
                   ${PROJECT_SOURCE_DIR} ${check})
endforeach()
add_test(NAME repository.problem_constants
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_repository.py
                 ${PROJECT_SOURCE_DIR} constants $<TARGET_FILE:uavplan_cli>)
# The example output in the README and docs/scenarios.md is what the program prints (timings
# aside); scripts/doc_examples.py --write regenerates it.
add_test(NAME doc_examples
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/doc_examples.py --check
                 $<TARGET_FILE:uavplan_cli> ${PROJECT_SOURCE_DIR}/README.md
                 ${PROJECT_SOURCE_DIR}/docs/scenarios.md)
set_tests_properties(doc_examples PROPERTIES RESOURCE_LOCK uavplan_doc_tmp)
# `uavplan view` in headless Chromium (tests/view_browser_test.py): the page renders with no
# JavaScript error, the canvas is not blank, terrain and trajectory are visible; on the paper
# preset and on a real DEM. Chromium and three.js come from scripts/deps.sh (test and build sets).
# The screenshots are read with matplotlib's PNG reader: the first interpreter that imports it,
# as the library chooses for the figures (src/experiment/plot.cpp; a pyenv python3 on PATH
# usually lacks Debian's python3-matplotlib).
set(UAVPLAN_VIEW_TEST_PYTHON ${Python3_EXECUTABLE})
foreach(candidate IN ITEMS ${Python3_EXECUTABLE} /usr/bin/python3)
  execute_process(COMMAND ${candidate} -c "import matplotlib, numpy" RESULT_VARIABLE mpl_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(mpl_rc EQUAL 0)
    set(UAVPLAN_VIEW_TEST_PYTHON ${candidate})
    break()
  endif()
endforeach()
foreach(case IN ITEMS paper boulder)
  if(case STREQUAL "paper")
    set(view_args --preset paper)
  else()
    set(view_args --scenario ${PROJECT_SOURCE_DIR}/examples/boulder_geo.json)
  endif()
  add_test(NAME view.browser.${case}
           COMMAND ${UAVPLAN_VIEW_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.py
                   $<TARGET_FILE:uavplan_cli> ${CMAKE_CURRENT_BINARY_DIR}/view_${case} ${view_args})
  # One browser at a time: each takes both cores while it renders in software.
  set_tests_properties(view.browser.${case} PROPERTIES TIMEOUT 600 RESOURCE_LOCK chromium)
endforeach()
# A planner registered by the program that links the CLI is reachable with --algo: the same
# CLI objects plus one file that registers "dp_again"; its cost is the DP's (460.0429 at n = 10).
add_executable(cli_registered_planner cli_registered_planner.cpp)
target_link_libraries(cli_registered_planner PRIVATE uavplan_cli_objects)
add_test(NAME cli_registered_planner
         COMMAND cli_registered_planner plan --preset paper --n 10 --algo dp_again)
set_tests_properties(cli_registered_planner PROPERTIES PASS_REGULAR_EXPRESSION "460\\.0429")

# Figures for papers (tests/check_figures.py): `experiment all --format pdf` writes every figure
# as a PDF a column or a page wide, no text under 8 pt or past the edge, no "Figure N" title.
add_test(NAME figures.paper_sizes
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_figures.py
                 $<TARGET_FILE:uavplan_cli> ${CMAKE_CURRENT_BINARY_DIR}/figures_pdf)
set_tests_properties(figures.paper_sizes PROPERTIES TIMEOUT 1800)
# A geo result's figures in its user's terms (tests/check_geo_figures.py): `plot` of the Boulder
# example draws lon/lat north up and metres over the relief's range, checked from the figures'
# artist trees against the DEM read with numpy. numpy: the interpreter the view test found.
add_test(NAME figures.geo_boulder
         COMMAND ${UAVPLAN_VIEW_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_geo_figures.py
                 $<TARGET_FILE:uavplan_cli> ${PROJECT_SOURCE_DIR}/examples/boulder_geo.json
                 ${CMAKE_CURRENT_BINARY_DIR}/figures_geo)
set_tests_properties(figures.geo_boulder PROPERTIES TIMEOUT 600)
# `plan` on a terminal shows its progress with the time left; off a terminal it prints none
# (tests/progress_tty_test.py, through a pseudo-terminal). A GA of many generations makes a run
# of some seconds, long enough for the estimate (it starts after 1 s and 2 % of the work); only
# the line's presence and format are checked, never a duration.
add_test(NAME progress.plan_tty
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/progress_tty_test.py
                 $<TARGET_FILE:uavplan_cli> plan --preset paper --algo ga --seed 1
                 --opt population=200 --opt generations=40000 --threads 1)
set_tests_properties(progress.plan_tty PROPERTIES TIMEOUT 600)
