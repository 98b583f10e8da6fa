// SPDX-License-Identifier: GPL-3.0-or-later
#include "point_text.hpp"

#include <gtest/gtest.h>

#include <sstream>

using manhole::apps::read_point_text;

TEST(PointText, ParsesCommentsBlanksCommasAndSigns) {
  std::istringstream in("# header\n1 2 3\n\n  -1.5\t+2e-3 4 # trailing\n5,6,7\r\n");
  auto r = read_point_text(in, "t");
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_EQ(r.points[1], Eigen::Vector3d(-1.5, 2e-3, 4));
  EXPECT_EQ(r.points[2], Eigen::Vector3d(5, 6, 7));
}

TEST(PointText, ErrorsNameFileAndLine) {
  struct Bad {
    const char* text;
    const char* needle;
  };
  for (const Bad& b : {Bad{"1 2 3\n1 2\n", "t:2: expected 3 numbers"}, Bad{"1 2 3 4\n", "t:1: expected 3 numbers"},
                       Bad{"1 x 3\n", "t:1: 'x' is not a finite number"}, Bad{"nan 1 2\n", "'nan' is not a finite"},
                       Bad{"1 inf 2\n", "'inf' is not a finite"}, Bad{"1 2 3e999\n", "'3e999'"},
                       Bad{"1.0.0 2 3\n", "'1.0.0'"}}) {
    std::istringstream in(b.text);
    auto r = read_point_text(in, "t");
    EXPECT_FALSE(r.ok) << b.text;
    EXPECT_NE(r.message.find(b.needle), std::string::npos) << r.message;
  }
}

TEST(PointText, MissingFile) {
  auto r = manhole::apps::read_point_text_file("/nonexistent/dir/points.xyz");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("cannot open"), std::string::npos);
}
