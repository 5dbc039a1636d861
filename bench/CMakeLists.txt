add_executable(uavplan_bench bench_planners.cpp)
target_link_libraries(uavplan_bench PRIVATE uavplan benchmark::benchmark)
add_executable(uavplan_seed_sweep seed_sweep.cpp)
target_link_libraries(uavplan_seed_sweep PRIVATE uavplan CLI11::CLI11)
