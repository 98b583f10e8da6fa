# SPDX-License-Identifier: GPL-3.0-or-later
# Google Benchmark programs (scripts/bench builds and runs them; results in docs/benchmarks.md).
# Not installed: they measure this build on this machine and are no part of the package.
add_executable(geometry_bench geometry_bench.cpp)
target_link_libraries(geometry_bench PRIVATE manhole::geometry benchmark::benchmark)
manhole_warnings(geometry_bench)
