// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/version.hpp>

#include <gtest/gtest.h>

#include <string>

// REQ: BLD-003
TEST(Version, HeaderAndLibraryAgreeWithTheProject) {
  // The project's version as CMake has it, the generated header's macros, and the linked library.
  EXPECT_EQ(std::string(MANHOLE_VERSION_STRING), std::string(MANHOLE_TEST_PROJECT_VERSION));
  const std::string from_macros = std::to_string(MANHOLE_VERSION_MAJOR) + "." + std::to_string(MANHOLE_VERSION_MINOR) + "." +
                                  std::to_string(MANHOLE_VERSION_PATCH);
  EXPECT_EQ(from_macros, std::string(MANHOLE_TEST_PROJECT_VERSION));
  const manhole::Version v = manhole::version();
  EXPECT_EQ(v.major, MANHOLE_VERSION_MAJOR);
  EXPECT_EQ(v.minor, MANHOLE_VERSION_MINOR);
  EXPECT_EQ(v.patch, MANHOLE_VERSION_PATCH);
  EXPECT_EQ(std::string(manhole::version_string()), from_macros);
}
