# SPDX-License-Identifier: GPL-3.0-or-later
# The overlay PNG: a picture of what the detector did on one frame. Its own component so that the flight
# library manhole::detection links no image codec (OpenCV imgcodecs, libpng) it never uses.
manhole_add_module(overlay
  SOURCES src/overlay.cpp
  PUBLIC_DEPS manhole::detection manhole::sensor
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs
  PACKAGES OpenCV
  COMPONENT_DEPS detection sensor geometry)

if(MANHOLE_BUILD_TESTS)
  manhole_add_gtest(overlay_tests SOURCES tests/overlay_test.cpp LIBS manhole::overlay)
endif()

if(MANHOLE_BUILD_TESTS AND BUILD_SHARED_LIBS)
  # The flight library links no image codec: libmanhole_detection.so does not need OpenCV's imgcodecs
  # (nor libpng), the overlay's does.
  # REQ: BLD-004
  add_test(NAME package_detection_links_no_image_codec
    COMMAND bash -c "readelf -d \"$1\" | grep NEEDED; if readelf -d \"$1\" | grep -E 'NEEDED.*(imgcodecs|libpng)'; then echo 'detection links an image codec'; exit 1; fi; readelf -d \"$2\" | grep -q 'NEEDED.*imgcodecs' && echo 'no codec in detection'"
            _ $<TARGET_FILE:manhole_detection> $<TARGET_FILE:manhole_overlay>)
  set_tests_properties(package_detection_links_no_image_codec PROPERTIES PASS_REGULAR_EXPRESSION "no codec in detection")
endif()
