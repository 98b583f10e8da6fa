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

add_executable(geometry_property_tests
  plane_property_test.cpp
  oriented_box_property_test.cpp
  pose_property_test.cpp
  clearance_property_test.cpp)
target_link_libraries(geometry_property_tests PRIVATE manhole::geometry rapidcheck_gtest rapidcheck
                      GTest::gtest GTest::gtest_main)
manhole_warnings(geometry_property_tests)

# The trailing space separates the defaults from a user's RC_PARAMS (RapidCheck splits on spaces).
gtest_discover_tests(geometry_property_tests
  TEST_PREFIX "property."
  DISCOVERY_TIMEOUT 60
  PROPERTIES
    ENVIRONMENT_MODIFICATION "RC_PARAMS=string_prepend:${MANHOLE_PROPERTY_RC_PARAMS} "
    LABELS property
    TIMEOUT 300)

# The association step (detection::Tracker): arrival order, flipped normals, means. ~0.2 s.
add_executable(detection_property_tests
  tracker_property_test.cpp)
target_link_libraries(detection_property_tests PRIVATE manhole::detection rapidcheck_gtest rapidcheck
                      GTest::gtest GTest::gtest_main)
manhole_warnings(detection_property_tests)

gtest_discover_tests(detection_property_tests
  TEST_PREFIX "property."
  DISCOVERY_TIMEOUT 60
  PROPERTIES
    ENVIRONMENT_MODIFICATION "RC_PARAMS=string_prepend:${MANHOLE_PROPERTY_RC_PARAMS} "
    LABELS property
    TIMEOUT 300)

# The map's collision checks and the planner's keep-out test (planning/). ~1 s.
add_executable(planning_property_tests
  planning_property_test.cpp)
target_link_libraries(planning_property_tests PRIVATE manhole::planning rapidcheck_gtest rapidcheck
                      GTest::gtest GTest::gtest_main)
manhole_warnings(planning_property_tests)

gtest_discover_tests(planning_property_tests
  TEST_PREFIX "property."
  DISCOVERY_TIMEOUT 60
  PROPERTIES
    ENVIRONMENT_MODIFICATION "RC_PARAMS=string_prepend:${MANHOLE_PROPERTY_RC_PARAMS} "
    LABELS property
    TIMEOUT 300)
