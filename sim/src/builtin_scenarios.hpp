// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The files of sim/scenarios/, compiled in by CMake (builtin_scenarios.cpp is generated from
// builtin_scenarios.cpp.in at configure time, so the built-ins are always the shipped files).

#include <span>
#include <string_view>

namespace manhole::sim::detail {

struct BuiltinScenario {
  std::string_view name;  ///< File name without .yaml.
  std::string_view yaml;  ///< File contents.
};

[[nodiscard]] std::span<const BuiltinScenario> builtin_scenarios() noexcept;

}  // namespace manhole::sim::detail
