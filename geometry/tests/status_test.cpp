// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/status.hpp>

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace mg = manhole::geometry;

namespace {

// Another module's enum, as sensor::Status or io::Status: the helpers serve every one.
enum class OtherStatus { ok, broken };

mg::Result<std::vector<int>, OtherStatus> make(bool good) {
  if (!good) return mg::fail<std::vector<int>>(OtherStatus::broken, "make: asked to fail");
  return mg::succeed(std::vector<int>{1, 2, 3});
}

struct Base {
  virtual ~Base() = default;
};
struct Derived : Base {};

mg::Result<std::shared_ptr<const Base>> base_pointer() {
  return mg::succeed<std::shared_ptr<const Base>>(std::make_shared<Derived>());
}

TEST(StatusHelpers, SucceedAndFailBuildResultsOfAnyStatusEnum) {
  const auto good = make(true);
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good.message.empty());
  EXPECT_EQ(good.value, (std::vector<int>{1, 2, 3}));

  const auto bad = make(false);
  EXPECT_EQ(bad.status, OtherStatus::broken);
  EXPECT_EQ(bad.message, "make: asked to fail");
  EXPECT_TRUE(bad.value.empty());

  const auto geometry_failure = mg::fail<double>(mg::Status::invalid_argument, "x < 0");
  static_assert(std::is_same_v<std::decay_t<decltype(geometry_failure)>, mg::Result<double>>);
  EXPECT_EQ(geometry_failure.status, mg::Status::invalid_argument);

  const auto p = base_pointer();
  ASSERT_TRUE(p.ok());
  EXPECT_NE(p.value, nullptr);
}

}  // namespace
