// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/clearance.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace mg = manhole::geometry;
using Eigen::Vector3d;

// REQ: GEO-007
TEST(PathClearance, PointBesideMiddleOfSegment) {
  mg::Points3 path{{0, 0, 0}, {2, 0, 0}};
  mg::Points3 pts{{1, 3, 0}, {1, 0.5, 0}, {5, 0, 0}};
  auto c = mg::path_clearance(path, pts);
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_DOUBLE_EQ(c->distance_m, 0.5);
  EXPECT_EQ(c->point_index, 1u);
  EXPECT_EQ(c->segment_index, 0u);
  EXPECT_TRUE(c->path_point.isApprox(Vector3d(1, 0, 0)));
  EXPECT_EQ(c->closest_point, Vector3d(1, 0.5, 0));
}

TEST(PathClearance, EndpointAndSecondSegment) {
  // Straight traversal: alignment point, manhole centre, point beyond.
  mg::Points3 path{{-1, 0, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0.2, 0}};
  mg::Points3 pts{{1.5, 0.2, 0}, {-3, 0, 0}};
  auto c = mg::path_clearance(path, pts);
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c->distance_m, 0.5, 1e-15);
  EXPECT_EQ(c->segment_index, 2u);  // indices are of the input path; segment 1 has zero length
  EXPECT_TRUE(c->path_point.isApprox(Vector3d(1, 0.2, 0)));
}

TEST(PathClearance, SingleVertexPathIsAPoint) {
  mg::Points3 path{{1, 1, 1}};
  mg::Points3 pts{{1, 1, 4}, {1, 3, 1}};
  auto c = mg::path_clearance(path, pts);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->distance_m, 2.0);
  EXPECT_EQ(c->point_index, 1u);
  EXPECT_EQ(c->segment_index, 0u);
}

TEST(PathClearance, ErrorsAreValues) {
  mg::Points3 path{{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(mg::path_clearance({}, path).status, mg::Status::empty_input);
  EXPECT_EQ(mg::path_clearance(path, {}).status, mg::Status::empty_input);
  mg::Points3 bad{{NAN, 0, 0}};
  EXPECT_EQ(mg::path_clearance(path, bad).status, mg::Status::non_finite_input);
  EXPECT_EQ(mg::path_clearance(bad, path).status, mg::Status::non_finite_input);
}

TEST(SphereSweep, ManholeTraversalClearOrNot) {
  // Rim of a 0.6 x 0.8 opening in the plane x = 0, path straight through its centre.
  mg::Points3 rim;
  for (int i = 0; i <= 60; ++i) {
    const double t = i / 60.0;
    rim.emplace_back(0, -0.3 + 0.6 * t, -0.4);
    rim.emplace_back(0, -0.3 + 0.6 * t, 0.4);
    rim.emplace_back(0, -0.3, -0.4 + 0.8 * t);
    rim.emplace_back(0, 0.3, -0.4 + 0.8 * t);
  }
  mg::Points3 path{{-1, 0, 0}, {0, 0, 0}, {1, 0, 0}};
  auto ok = mg::sphere_sweep_clear(path, rim, 0.25, 0.04);
  ASSERT_TRUE(ok.ok());
  EXPECT_NEAR(ok->clearance.distance_m, 0.3, 1e-12);
  EXPECT_TRUE(ok->clear);
  EXPECT_NEAR(ok->slack_m, 0.01, 1e-12);
  auto tight = mg::sphere_sweep_clear(path, rim, 0.28, 0.04);
  ASSERT_TRUE(tight.ok());
  EXPECT_FALSE(tight->clear);
  EXPECT_EQ(mg::sphere_sweep_clear(path, rim, -0.1, 0.0).status, mg::Status::invalid_argument);
  EXPECT_EQ(mg::sphere_sweep_clear(path, rim, 0.1, NAN).status, mg::Status::invalid_argument);
}
