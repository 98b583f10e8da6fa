# SPDX-License-Identifier: GPL-3.0-or-later
# A deck manhole whose side view poses do not fit in its own compartment (issue 26's second finding):
# c1 | c2 at floor level, joined by the wall manhole m1; c3 on top of c2, joined by the deck manhole m2.
# c2 is 2.4 x 2.4 m: from 1.6-2.4 m a pose that keeps the whole deck opening inside a level OS0's beams
# lies 1.4-2.1 m off the opening's axis, outside c2 (in c1, behind the solid wall). Viewed from there,
# m2 is never re-detected. The mission must not call it false: only poses with the opening in line of
# sight are used (a closer one inside c2), and c3 is visited.
version: 1
name: view-behind-wall
plate_thickness_m: 0.012
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 2.4, 2.5]}
  - {id: c2, min: [3.0, 0.0, 0.0], max: [5.4, 2.4, 2.5]}
  - {id: c3, min: [3.0, 0.0, 2.5], max: [5.4, 2.4, 5.0]}
manholes:
  - {id: m1, between: [c1, c2], center: [3.0, 1.2, 1.0], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
  - {id: m2, between: [c2, c3], center: [4.2, 1.2, 2.5], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
obstacles:
  - {id: c1-south-bar, min: [0.0, 0.0, 1.80], max: [3.0, 0.10, 1.86]}
  - {id: c2-pipe, min: [3.0, 2.1, 0.0], max: [5.4, 2.3, 0.2]}
start: [1.2, 1.2, 1.2]
