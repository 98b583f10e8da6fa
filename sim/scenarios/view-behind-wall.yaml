# SPDX-License-Identifier: GPL-3.0-or-later
# A deck manhole whose nearest side view poses lie in the neighbouring compartment, behind a solid wall
# (issue 26's second finding): c1 | c2 at floor level, joined by the wall manhole m1; c3 on top of c2,
# joined by the deck manhole m2, 0.9 m from the c1 | c2 wall. The robot starts in c2 beside m1, passes
# m1 first, and selects m2 from c1: the poses nearest to it, 2 m from m2 at 30°, are in c1, where
# the wall hides m2. The old selection flew there, saw nothing in 3 s and called m2 false, and c3 was
# never explored. A view pose is now used only with the opening in line of sight (its own compartment's
# side first), and no true manhole may end `false_manhole`.
version: 1
name: view-behind-wall
plate_thickness_m: 0.012
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.6, 2.5]}
  - {id: c2, min: [3.0, 0.0, 0.0], max: [7.2, 3.6, 2.5]}
  - {id: c3, min: [3.0, 0.0, 2.5], max: [7.2, 3.6, 5.0]}
manholes:
  - {id: m1, between: [c1, c2], center: [3.0, 1.0, 1.0], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
  - {id: m2, between: [c2, c3], center: [3.9, 2.4, 2.5], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
obstacles:
  - {id: c1-south-bar, min: [0.0, 0.0, 1.80], max: [3.0, 0.10, 1.86]}
  - {id: c2-pipe, min: [3.0, 3.3, 0.0], max: [7.2, 3.5, 0.2]}
start: [4.0, 0.7, 1.2]
