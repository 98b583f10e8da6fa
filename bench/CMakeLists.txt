# SPDX-License-Identifier: GPL-3.0-or-later
# Google Benchmark programs (scripts/bench builds and runs them; results in docs/benchmarks.md).
# Not installed: they measure this build on this machine and are no part of the package.
add_executable(geometry_bench geometry_bench.cpp)
target_link_libraries(geometry_bench PRIVATE manhole::geometry benchmark::benchmark)
manhole_warnings(geometry_bench)

# One simulated frame per scenario, frame size, backend and thread count (docs/simulator.md).
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE manhole::sim benchmark::benchmark)
target_compile_definitions(sim_bench PRIVATE MANHOLE_BENCH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
manhole_warnings(sim_bench)
