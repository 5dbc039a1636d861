add_executable(uavplan_bench bench_planners.cpp)
target_link_libraries(uavplan_bench PRIVATE uavplan benchmark::benchmark)
