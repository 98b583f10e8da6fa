# SPDX-License-Identifier: GPL-3.0-or-later
# Google Benchmark programs (scripts/bench builds and runs them; results in docs/benchmarks.md).
# Not installed: they measure this build on this machine and are no part of the package.
add_executable(geometry_bench geometry_bench.cpp)
target_link_libraries(geometry_bench PRIVATE manhole::geometry benchmark::benchmark)
manhole_warnings(geometry_bench)

# One simulated frame per scenario, frame size, backend and thread count (docs/simulator.md).
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE manhole::sim_testing benchmark::benchmark)
manhole_warnings(sim_bench)

# detect() and its stages on simulated frames of the real calibration, and the memory floor (docs/detector.md).
add_executable(detection_bench detection_bench.cpp)
target_link_libraries(detection_bench PRIVATE manhole::detection manhole::sim_testing opencv_core opencv_imgproc benchmark::benchmark)
manhole_warnings(detection_bench)

# Measured detection quality (not timed; writes JSON + CSV and prints the table of docs/detector.md).
add_executable(detection_quality detection_quality.cpp)
target_link_libraries(detection_quality PRIVATE manhole::detection manhole::sim_testing nlohmann_json::nlohmann_json)
manhole_warnings(detection_quality)

# The volumetric map (integration per insertion mode and resolution, sphere queries, gain) and one
# exploration-planner iteration (docs/planning.md).
add_executable(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE manhole::planning manhole::sim_testing benchmark::benchmark)
manhole_warnings(planning_bench)

# The sensor's noise, missing returns and mixed pixels measured on the real Ouster recordings: the defaults of
# sim::SensorModel::calibrated (not timed; JSON + CSV, docs/simulator.md).
add_executable(sensor_calibration sensor_calibration.cpp)
target_link_libraries(sensor_calibration PRIVATE manhole::io manhole::geometry manhole::sensor nlohmann_json::nlohmann_json)
target_compile_definitions(sensor_calibration PRIVATE MANHOLE_BENCH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
manhole_warnings(sensor_calibration)
