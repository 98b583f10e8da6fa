# SPDX-License-Identifier: GPL-3.0-or-later
# Manhole detection (Algorithm 1 of the paper) on one frame, and association of detections over time
# (the paper's set H). OpenCV does the image work (Canny, contours; no image codecs: the overlay PNG is
# the overlay/ component), geometry/ the exact planes and boxes,
# FLANN the nearest-set search of the tracker. Heavy headers stay in the .cpp files.
manhole_add_module(detection
  SOURCES src/status.cpp src/allocator.cpp src/detector.cpp src/edges.cpp src/prepare.cpp src/config_yaml.cpp src/tracker.cpp
  PUBLIC_DEPS manhole::sensor manhole::geometry
  PRIVATE_DEPS opencv_core opencv_imgproc yaml-cpp flann::flann_cpp_s
  PACKAGES OpenCV yaml-cpp flann
  COMPONENT_DEPS sensor geometry)

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(detection_tests
    SOURCES tests/detector_test.cpp tests/config_test.cpp tests/tracker_test.cpp
            tests/real_frames_test.cpp tests/input_checks_test.cpp
    LIBS manhole::detection manhole::overlay manhole::sim_testing manhole::io opencv_core opencv_imgproc)
  # A program of its own: it replaces the global operator new to fail allocations on demand.
  manhole_add_gtest(tracker_out_of_memory_tests SOURCES tests/tracker_out_of_memory_test.cpp LIBS manhole::detection manhole::geometry_testing)
endif()

if(MANHOLE_BUILD_TESTS AND BUILD_SHARED_LIBS)
  # Hidden visibility: libmanhole_detection.so exports the public API (Detector, Tracker, the config
  # reader), not the detector's internals (detail::, src/ helpers; fill_isolated_holes and
  # prepare_pixels are the exceptions, for detection_tests) nor the template instantiations of OpenCV, yaml-cpp, FLANN or Eigen
  # it uses (as code: the typeinfo of exception types stays visible, as it must). It exported 357
  # symbols before hidden visibility, 57 after (docs/integration.md).
  # REQ: BLD-006
  add_test(NAME package_detection_exports_only_its_api
    COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/check_exports.sh $<TARGET_FILE:manhole_detection> 100
            "+manhole::detection::Detector::create(" "+manhole::detection::Detector::detect(" "+manhole::detection::Tracker::add("
            "+manhole::detection::parse_detector_config(" "+manhole::detection::keep_heap_for_realtime("
            "-manhole::detection::detail::(refine_edges|FrameRun|DetectorScratch)" "-^[0-9a-f]+ [TW] ([A-Za-z_:*&]+ )?(YAML|cv|flann|Eigen)::")
  set_tests_properties(package_detection_exports_only_its_api PROPERTIES PASS_REGULAR_EXPRESSION "exports OK")
endif()
