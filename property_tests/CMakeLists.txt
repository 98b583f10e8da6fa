# SPDX-License-Identifier: GPL-3.0-or-later
# Property-based tests of manhole::geometry, manhole::detection and manhole::planning (RapidCheck properties run as
# GoogleTest tests).
#
# Case count and seed. RapidCheck reads RC_PARAMS from the environment ("key=value key=value", a
# later key wins). Every property test gets MANHOLE_PROPERTY_RC_PARAMS *prepended* to RC_PARAMS
# (ENVIRONMENT_MODIFICATION string_prepend), so:
#   - by default, CI runs each property with 1000 successful cases from a fixed seed (deterministic);
#   - whatever you put in RC_PARAMS when calling ctest comes later and therefore wins, key by key:
#       RC_PARAMS="seed=12345" ctest -R property           # same case count, another seed
#       RC_PARAMS="max_success=10000" ctest -R property    # more cases, the fixed seed
#   - or change the default at configure time: -DMANHOLE_PROPERTY_RC_PARAMS="max_success=200 seed=7".
# Each test prints the configuration it used on stderr ("Using configuration: seed=..."; see
# `ctest --output-on-failure` or `-V`). To replay, run with that seed. A failing property also prints a
# `RC_PARAMS="reproduce=..."` line: run the test binary with it to re-run just the shrunk counterexample:
#   RC_PARAMS="reproduce=..." ./property_tests/geometry_property_tests --gtest_filter='Suite.name'
# Running the binary directly (outside ctest) gets no defaults: pass RC_PARAMS yourself, e.g.
#   RC_PARAMS="max_success=1000 seed=20240611" ./property_tests/geometry_property_tests
# Run time (2 cores): ~15 s in RelWithDebInfo, ~2.5 min with MANHOLE_SANITIZE (ctest -j2), of which
# OrientedBox3dProperty (CGAL's optimiser, ~10 ms per call whatever the set size) is ~14 s / ~2 min;
# `ctest -L property` selects the suite.

set(MANHOLE_PROPERTY_RC_PARAMS "max_success=1000 seed=20240611"
    CACHE STRING "RapidCheck parameters of the property tests (RC_PARAMS given to ctest override them key by key)")
# ctest's limit per property [s]. The coverage build (scripts/coverage: instrumented, nothing inlined)
# runs CGAL's 3-D box optimiser ~25x slower than RelWithDebInfo and sets it higher.
set(MANHOLE_PROPERTY_TIMEOUT 300 CACHE STRING "ctest TIMEOUT of each property test [s]")

# manhole_add_property_test(NAME LIB SOURCES...): one RapidCheck program, its properties as ctest tests
# "property.Suite.name" labelled `property`, with the default RC_PARAMS prepended. The trailing space
# separates the defaults from a user's RC_PARAMS (RapidCheck splits on spaces).
function(manhole_add_property_test name lib)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${lib} rapidcheck_gtest rapidcheck GTest::gtest GTest::gtest_main)
  manhole_warnings(${name})
  gtest_discover_tests(${name}
    TEST_PREFIX "property."
    DISCOVERY_TIMEOUT 60
    PROPERTIES
      ENVIRONMENT_MODIFICATION "RC_PARAMS=string_prepend:${MANHOLE_PROPERTY_RC_PARAMS} "
      LABELS property
      TIMEOUT ${MANHOLE_PROPERTY_TIMEOUT})
endfunction()

manhole_add_property_test(geometry_property_tests manhole::geometry
  plane_property_test.cpp oriented_box_property_test.cpp pose_property_test.cpp clearance_property_test.cpp)

# The association step (detection::Tracker): arrival order, flipped normals, means. ~0.2 s.
manhole_add_property_test(detection_property_tests manhole::detection tracker_property_test.cpp)

# The map's collision checks and the planner's keep-out test (planning/). ~14 s at 1000 cases.
manhole_add_property_test(planning_property_tests manhole::planning planning_property_test.cpp)
