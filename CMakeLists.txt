# uavplan: 3-D UAV trajectory planning over terrain (DP / GA / DPGA).
cmake_minimum_required(VERSION 3.25)
project(uavplan VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "3-D UAV trajectory planning over terrain (DP, A*, GA, DPGA)")
# The licence of the code (LICENSE, Apache-2.0); the data in data/dem carry their own, listed in
# data/dem/PROVENANCE.md. The installed package states it as uavplan_LICENSE.
set(UAVPLAN_LICENSE "Apache-2.0")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# A parent project (add_subdirectory / FetchContent) chooses its own build type and does not get
# our tests, benchmarks, examples or install rules unless it asks for them.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UAVPLAN_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(UAVPLAN_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(UAVPLAN_BUILD_EXAMPLES "Build the programs in examples/ (run as tests with the suite)"
       ${PROJECT_IS_TOP_LEVEL})
option(UAVPLAN_INSTALL "Install the library, headers, CLI and CMake package"
       ${PROJECT_IS_TOP_LEVEL})

include(GNUInstallDirs)
# Sanitizer and fuzz builds (UAVPLAN_SANITIZE, UAVPLAN_BUILD_FUZZ): flags for every target.
include(tests/fuzz/sanitizers.cmake)

find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GDAL CONFIG REQUIRED)
# libzip: the consistency check of zip archives before GDAL reads them (the GDAL module only).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# PROJ's C API for the geoid grids (vertical datums; the GDAL module alone links it).
find_package(PROJ CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Continuous refinement (src/refine): Debian's libnlopt-cxx-dev ships NLoptConfig.cmake twice
# (nlopt and nlopt_cxx); either target carries the C API that nlopt.hpp wraps.
find_package(NLopt CONFIG REQUIRED)
if(TARGET NLopt::nlopt)
  set(UAVPLAN_NLOPT_TARGET NLopt::nlopt)
else()
  set(UAVPLAN_NLOPT_TARGET NLopt::nlopt_cxx)
endif()

file(GLOB_RECURSE UAVPLAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The GDAL module's sources are not the library's (below).
list(FILTER UAVPLAN_SOURCES EXCLUDE REGEX "/src/terrain/gdal_module/")
add_library(uavplan STATIC ${UAVPLAN_SOURCES})
add_library(uavplan::uavplan ALIAS uavplan)
# The public headers are C++20; a consumer gets the standard with the target.
target_compile_features(uavplan PUBLIC cxx_std_20)
target_include_directories(uavplan
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Public headers include nlohmann/json.hpp and nothing else outside the standard library, so JSON
# is the one PUBLIC dependency. OpenMP (GA / DPGA parallelism), NLopt (refinement), Threads and
# dlopen are PRIVATE; the library is static, so CMake still puts them on a consumer's link line
# ($<LINK_ONLY:...>) and uavplanConfig.cmake finds each of them. GDAL is not linked at all: it is
# reached through the module below, opened on first use.
target_link_libraries(uavplan PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(uavplan PRIVATE Threads::Threads OpenMP::OpenMP_CXX ${UAVPLAN_NLOPT_TARGET}
                                      ${CMAKE_DL_LIBS})
# The version on version.cpp alone, so that a version change rebuilds one object.
set_source_files_properties(src/core/version.cpp PROPERTIES COMPILE_DEFINITIONS
  "UAVPLAN_VERSION=\"${PROJECT_VERSION}\"")
# Where the experiment figures find scripts/plots and `view` its page template
# (src/experiment/share_dirs.cpp) when no path beside the program has them: the installed copy (a
# program outside the install prefix linking the installed library), then the source tree (a
# build tree that is not inside it). Both are only candidates, checked for the files at run time.
# Set on share_dirs.cpp alone so that the other objects do not depend on where the tree lives
# (ccache shares them between checkouts).
set_source_files_properties(src/experiment/share_dirs.cpp PROPERTIES COMPILE_DEFINITIONS
  "UAVPLAN_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/uavplan\";UAVPLAN_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\"")
# -fno-math-errno changes no result; it lets libm calls skip the errno wrapper.
target_compile_options(uavplan PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno)

# GDAL behind a module (src/terrain/detail/gdal_backend.hpp): every GDAL/OGR/CPL call of the
# library lives in libuavplan_gdal.so, which links GDAL and not the library, and which the library
# opens with dlopen the first time it needs a raster, a CRS or an OGR file. A program that plans
# without one never loads GDAL's ~116 shared libraries (docs/performance.md, "Start-up"). Built
# beside the CLI (the first place the loader looks) and installed to <libdir>/uavplan.
add_library(uavplan_gdal MODULE src/terrain/gdal_module/gdal_module.cpp)
target_include_directories(uavplan_gdal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(uavplan_gdal PRIVATE GDAL::GDAL PkgConfig::LIBZIP PROJ::proj)
target_compile_features(uavplan_gdal PRIVATE cxx_std_20)
target_compile_options(uavplan_gdal PRIVATE -Wall -Wextra -Wpedantic)
# Only the entry (uavplan_gdal_backend) is exported: a smaller dynamic symbol table to resolve.
set_target_properties(uavplan_gdal PROPERTIES CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON
                                              LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Whatever links the library may need the module at run time.
add_dependencies(uavplan uavplan_gdal)
# Where the loader looks (src/terrain/gdal_backend.cpp): relative to the running program's
# directory as installed (bin -> <libdir>/uavplan), this build tree, the configured install
# directory. Set on that file alone, like plot.cpp's directories below.
file(RELATIVE_PATH UAVPLAN_GDAL_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/uavplan)
set_source_files_properties(src/terrain/gdal_backend.cpp PROPERTIES COMPILE_DEFINITIONS
  "UAVPLAN_GDAL_MODULE_FROM_BINDIR=\"${UAVPLAN_GDAL_FROM_BINDIR}\";UAVPLAN_GDAL_MODULE_BUILD_PATH=\"$<TARGET_FILE:uavplan_gdal>\";UAVPLAN_GDAL_MODULE_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/uavplan\"")

# The command line as objects, so that a program with planners of its own registered at start-up
# links the same CLI (tests: cli_registered_planner) and reaches them with --algo.
add_library(uavplan_cli_objects OBJECT apps/main.cpp apps/cli_options.cpp apps/scenario_cmd.cpp
  apps/plan_cmd.cpp apps/eval_cmd.cpp apps/planners_cmd.cpp apps/experiment_cmd.cpp
  apps/plot_cmd.cpp apps/export_cmd.cpp apps/view_cmd.cpp
  apps/batch_cmd.cpp)
target_link_libraries(uavplan_cli_objects PUBLIC uavplan CLI11::CLI11)
target_compile_options(uavplan_cli_objects PRIVATE -Wall -Wextra)
add_executable(uavplan_cli)
set_target_properties(uavplan_cli PROPERTIES OUTPUT_NAME uavplan)
target_link_libraries(uavplan_cli PRIVATE uavplan_cli_objects)

include(cmake/uavplan_python.cmake)
if(UAVPLAN_PYTHON)
  if(UAVPLAN_BUILD_TESTS)
    enable_testing()  # before python/, whose pytest suite is a ctest test
  endif()
  add_subdirectory(python)
endif()

# uavplan-mpi: `batch` and `experiment` across MPI ranks (docs/batch.md, docs/experiments.md).
# Optional: without MPI the build and the `uavplan` program are as before; uavplan itself never
# links MPI (its start-up stays light).
# Not under the sanitizers: Open MPI's own allocations would be reported as leaks.
if(NOT UAVPLAN_SANITIZE AND NOT UAVPLAN_BUILD_FUZZ)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  add_executable(uavplan_mpi apps/mpi_main.cpp apps/batch_cmd.cpp apps/experiment_cmd.cpp
                           apps/cli_options.cpp)
  set_target_properties(uavplan_mpi PROPERTIES OUTPUT_NAME uavplan-mpi)
  target_link_libraries(uavplan_mpi PRIVATE uavplan CLI11::CLI11 MPI::MPI_CXX)
  target_compile_options(uavplan_mpi PRIVATE -Wall -Wextra)
endif()

if(UAVPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(UAVPLAN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(UAVPLAN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Install and package: `cmake --install build --prefix P`, then find_package(uavplan) with
# CMAKE_PREFIX_PATH=P gives uavplan::uavplan (docs/library.md).
if(UAVPLAN_INSTALL)
  include(CMakePackageConfigHelpers)
  set(UAVPLAN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/uavplan)
  install(TARGETS uavplan EXPORT uavplanTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/uavplan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS uavplan_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS uavplan_gdal LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/uavplan)
  install(DIRECTORY scripts/plots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/uavplan/plots
          FILES_MATCHING PATTERN "*.py")
  install(FILES LICENSE NOTICE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/uavplan)
  install(FILES share/view/mission.html DESTINATION ${CMAKE_INSTALL_DATADIR}/uavplan/view)
  install(EXPORT uavplanTargets NAMESPACE uavplan:: DESTINATION ${UAVPLAN_CMAKE_DIR})
  configure_package_config_file(cmake/uavplanConfig.cmake.in
                                ${CMAKE_CURRENT_BINARY_DIR}/uavplanConfig.cmake
                                INSTALL_DESTINATION ${UAVPLAN_CMAKE_DIR})
  # 0.x: a minor release may change the API, so only the same minor version is compatible.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/uavplanConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uavplanConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/uavplanConfigVersion.cmake
          DESTINATION ${UAVPLAN_CMAKE_DIR})
endif()

if(UAVPLAN_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
