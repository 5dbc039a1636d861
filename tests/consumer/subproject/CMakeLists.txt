# uavplan added with add_subdirectory by a parent project (configured, not built): the parent
# keeps its own build type and gets the library and its uavplan::uavplan alias, but none of
# uavplan's tests, benchmarks, examples or install rules unless it asks for them.
cmake_minimum_required(VERSION 3.25)
project(uavplan_parent LANGUAGES CXX)

add_subdirectory(${UAVPLAN_SOURCE_DIR} uavplan)

if(NOT TARGET uavplan::uavplan)
  message(FATAL_ERROR "add_subdirectory(uavplan) gives no uavplan::uavplan")
endif()
if(CMAKE_BUILD_TYPE)
  message(FATAL_ERROR "uavplan set the parent's CMAKE_BUILD_TYPE to '${CMAKE_BUILD_TYPE}'")
endif()
foreach(t test_cli uavplan_bench example_paper_planners)
  if(TARGET ${t})
    message(FATAL_ERROR "uavplan added its target ${t} to a parent project")
  endif()
endforeach()
foreach(v UAVPLAN_BUILD_TESTS UAVPLAN_BUILD_BENCH UAVPLAN_BUILD_EXAMPLES UAVPLAN_INSTALL)
  if(${v})
    message(FATAL_ERROR "${v} defaults to ON in a parent project")
  endif()
endforeach()
