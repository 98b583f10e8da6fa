# SPDX-License-Identifier: GPL-3.0-or-later
# A tiny outside project that uses the installed manhole package:
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.22)
project(manhole_consumer LANGUAGES CXX)
set(MANHOLE_CONSUMER_COMPONENTS "geometry;io;detection;planning" CACHE STRING "Components to ask find_package(manhole) for")
find_package(manhole 0.1 CONFIG REQUIRED COMPONENTS ${MANHOLE_CONSUMER_COMPONENTS})
add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
# io pulls in sensor (and geometry) by itself: the package loads component dependencies.
target_link_libraries(consumer PRIVATE manhole::geometry manhole::io manhole::detection manhole::planning)
