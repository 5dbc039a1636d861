# uavplan: 3-D UAV trajectory planning over terrain (DP / GA / DPGA).
cmake_minimum_required(VERSION 3.25)
project(uavplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UAVPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UAVPLAN_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Sanitizer and fuzz builds (UAVPLAN_SANITIZE, UAVPLAN_BUILD_FUZZ): flags for every target.
include(tests/fuzz/sanitizers.cmake)

find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GDAL CONFIG REQUIRED)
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
add_library(uavplan STATIC ${UAVPLAN_SOURCES})
target_include_directories(uavplan
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(uavplan PUBLIC nlohmann_json::nlohmann_json GDAL::GDAL Threads::Threads)
# GA / DPGA parallelism (population evaluation, GA runs of a DPGA stage).
target_link_libraries(uavplan PUBLIC OpenMP::OpenMP_CXX)
target_link_libraries(uavplan PRIVATE ${UAVPLAN_NLOPT_TARGET})
target_compile_definitions(uavplan PRIVATE UAVPLAN_VERSION="${PROJECT_VERSION}")
# Where the experiment figures find scripts/plots when the build tree is elsewhere.
target_compile_definitions(uavplan PRIVATE UAVPLAN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# -fno-math-errno changes no result; it lets libm calls skip the errno wrapper.
target_compile_options(uavplan PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno)

add_executable(uavplan_cli apps/uavplan_main.cpp)
set_target_properties(uavplan_cli PROPERTIES OUTPUT_NAME uavplan)
target_link_libraries(uavplan_cli PRIVATE uavplan CLI11::CLI11)
target_compile_options(uavplan_cli PRIVATE -Wall -Wextra)

if(UAVPLAN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(UAVPLAN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(UAVPLAN_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
