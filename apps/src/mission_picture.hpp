// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The mission picture like the paper's Fig. 7: top-down, the truth's compartment walls and manholes, the
// map's occupied voxels, the true path coloured by phase, each estimated manhole labelled with its status.
#include <manhole/closedloop/mission_run.hpp>
#include <manhole/sim/world.hpp>

#include <string>

namespace manhole::apps {

/// Writes the PNG (OpenCV). Returns an empty string or the error ("cannot write ...").
[[nodiscard]] std::string write_mission_picture(const std::string& path, const sim::World& world,
                                                const closedloop::MissionOutput& run, const std::string& title);

}  // namespace manhole::apps
