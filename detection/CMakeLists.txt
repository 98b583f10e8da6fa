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
endif()
