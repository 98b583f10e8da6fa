// SPDX-License-Identifier: GPL-3.0-or-later
#include <manhole/geometry/status.hpp>

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace mg = manhole::geometry;

namespace {

// Another module's enum, as sensor::Status or io::Status: the helpers serve every one.
enum class OtherStatus { ok, broken };
// Found by argument-dependent lookup, as each module's to_string(Status): names the status when the
// value of a failure is accessed.
[[maybe_unused]] std::string_view to_string(OtherStatus s) noexcept { return s == OtherStatus::ok ? "ok" : "broken"; }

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
  EXPECT_EQ(good.value(), (std::vector<int>{1, 2, 3}));

  const auto bad = make(false);
  EXPECT_EQ(bad.status, OtherStatus::broken);
  EXPECT_EQ(bad.message, "make: asked to fail");
  EXPECT_FALSE(bad.ok());

  const auto geometry_failure = mg::fail<double>(mg::Status::invalid_argument, "x < 0");
  static_assert(std::is_same_v<std::decay_t<decltype(geometry_failure)>, mg::Result<double>>);
  EXPECT_EQ(geometry_failure.status, mg::Status::invalid_argument);

  const auto p = base_pointer();
  ASSERT_TRUE(p.ok());
  EXPECT_NE(p.value(), nullptr);
}

// A type with invariants and no default constructor, as Detector or World.
class Anchored {
 public:
  explicit Anchored(int id) : id_(id) {}
  [[nodiscard]] int id() const noexcept { return id_; }

 private:
  int id_;
};
static_assert(!std::is_default_constructible_v<Anchored>);
// A Result needs no default constructor of T, and has none itself (there is no "empty" result).
static_assert(std::is_move_constructible_v<mg::Result<Anchored>>);
static_assert(!std::is_default_constructible_v<mg::Result<Anchored>>);
// The accessors never throw: a failure's value is a checked precondition (the death tests below).
static_assert(noexcept(std::declval<const mg::Result<Anchored>&>().value()));
static_assert(noexcept(*std::declval<mg::Result<Anchored>&>()));
static_assert(noexcept(std::declval<mg::Result<std::unique_ptr<int>>&&>().value()));
static_assert(noexcept(mg::fail<Anchored>(mg::Status::invalid_argument, std::string())));
// On an rvalue the value comes out by value (moved), so a reference to it cannot dangle.
static_assert(std::is_same_v<decltype(std::declval<mg::Result<Anchored>&&>().value()), Anchored>);
static_assert(std::is_same_v<decltype(std::declval<mg::Result<Anchored>&>().value()), Anchored&>);
static_assert(std::is_same_v<decltype(std::declval<const mg::Result<Anchored>&>().value()), const Anchored&>);

mg::Result<Anchored> anchor(int id) {
  if (id < 0) return mg::fail<Anchored>(mg::Status::invalid_argument, "anchor: id " + std::to_string(id) + " < 0");
  return mg::succeed(Anchored(id));
}

TEST(Result, HoldsATypeWithoutADefaultConstructor) {
  auto a = anchor(7);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(static_cast<bool>(a));
  EXPECT_EQ(a.value().id(), 7);
  EXPECT_EQ((*a).id(), 7);
  EXPECT_EQ(a->id(), 7);
  const auto& ca = a;
  EXPECT_EQ(ca->id(), 7);
  // Assignable and copyable like any value.
  a = anchor(8);
  const auto copy = a;
  EXPECT_EQ(copy.value().id(), 8);
  EXPECT_EQ(a.value().id(), 8);
}

TEST(Result, AFailureCarriesItsStatusAndMessageAndNoValue) {
  const auto f = anchor(-2);
  EXPECT_FALSE(f.ok());
  EXPECT_FALSE(static_cast<bool>(f));
  EXPECT_EQ(f.status, mg::Status::invalid_argument);
  EXPECT_EQ(f.message, "anchor: id -2 < 0");
  // A failure replaced by a success holds the value, and back.
  auto r = anchor(-1);
  r = anchor(3);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->id(), 3);
  r = anchor(-1);
  EXPECT_EQ(r.status, mg::Status::invalid_argument);
  EXPECT_EQ(r.message, "anchor: id -1 < 0");
}

mg::Result<std::unique_ptr<int>, OtherStatus> owned(int v) { return mg::succeed(std::make_unique<int>(v)); }

TEST(Result, MovesAMoveOnlyValueOut) {
  auto r = owned(5);
  ASSERT_TRUE(r.ok());
  std::unique_ptr<int> p = std::move(r).value();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(*p, 5);
  // The result still holds its (moved-from) value.
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.value(), nullptr);

  auto s = owned(6);
  std::unique_ptr<int> q = *std::move(s);
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(*q, 6);
  EXPECT_EQ(s.value(), nullptr);

  // Straight out of a temporary, and in place through the lvalue reference.
  std::unique_ptr<int> t = owned(9).value();
  EXPECT_EQ(*t, 9);
  auto u = owned(1);
  *u.value() = 2;
  EXPECT_EQ(*u.value(), 2);
  u.value() = std::make_unique<int>(3);
  EXPECT_EQ(**u, 3);
}

TEST(Result, ReferencesToATemporarysValueDoNotDangle) {
  // value() of an rvalue returns the value itself: the loop's range and the reference own it.
  int sum = 0;
  for (int x : make(true).value()) sum += x;
  EXPECT_EQ(sum, 6);
  const auto& v = make(true).value();
  EXPECT_EQ(v, (std::vector<int>{1, 2, 3}));
}

TEST(ResultDeathTest, TheValueOfAFailureIsACheckedProgrammingError) {
  const auto bad = make(false);
  EXPECT_DEATH((void)bad.value(), "value of a failed Result accessed \\(status broken: make: asked to fail\\)");
  EXPECT_DEATH((void)*anchor(-3), "status invalid_argument: anchor: id -3 < 0");
  EXPECT_DEATH((void)anchor(-4)->id(), "status invalid_argument: anchor: id -4 < 0");
  EXPECT_DEATH((void)mg::fail<int>(mg::Status::ok, "not a failure"), "failure called with status ok");
}

}  // namespace
