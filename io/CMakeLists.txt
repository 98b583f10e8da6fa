# SPDX-License-Identifier: GPL-3.0-or-later
# Point-cloud and range-image files: PCD v0.7, PLY, 16-bit range PNG, the robot's occlusion mask PNG.
# Every reader takes the bytes (std::string_view) so that fuzz/ can call it; load_* and save_* are the file wrappers.
# PCD binary_compressed is LZF, implemented in src/lzf.cpp (liblzf is not a dependency).
manhole_add_module(io
  SOURCES src/status.cpp src/detector_frame.cpp src/file.cpp src/lzf.cpp src/frame_support.cpp src/pcd.cpp src/ply.cpp src/png_check.cpp src/range_png.cpp src/occlusion_mask.cpp src/ouster_packets.cpp src/ouster_pcap.cpp
  PUBLIC_DEPS manhole::sensor
  PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc PkgConfig::PCAP
  PACKAGES OpenCV PCAP
  COMPONENT_DEPS sensor geometry)

if(MANHOLE_BUILD_TESTS)
  find_package(ZLIB REQUIRED)
  find_package(OpenSSL REQUIRED)  # MD5 of decoded fields, compared with Ouster's own digests
  manhole_add_gtest(io_tests
    SOURCES tests/lzf_test.cpp tests/pcd_test.cpp tests/ply_test.cpp tests/range_png_test.cpp tests/occlusion_mask_test.cpp
            tests/corpus_test.cpp tests/ouster_pcap_test.cpp tests/pcl_samples_test.cpp tests/detector_frame_test.cpp
    # the PNG tests decode with OpenCV too; zlib writes the PNG layouts OpenCV cannot (grey + alpha, palette)
    LIBS manhole::io opencv_core opencv_imgcodecs opencv_imgproc ZLIB::ZLIB OpenSSL::Crypto nlohmann_json::nlohmann_json)
endif()
