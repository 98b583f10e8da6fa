# SPDX-License-Identifier: GPL-3.0-or-later
# Paper experiment 2: four 3.0 x 2.4 x 2.5 m compartments in a 2 x 2 block, joined at right angles in
# the chain c1 - c2 - c3 - c4 (c1 at the origin, c2 along +x, c3 above c2 along +y, c4 beside c3).
# c1 and c4 are neighbours without a manhole: the robot starts in c1 and must go round through c2, c3.
version: 1
name: right-angle
plate_thickness_m: 0.01
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 2.4, 2.5]}
  - {id: c2, min: [3.0, 0.0, 0.0], max: [6.0, 2.4, 2.5]}
  - {id: c3, min: [3.0, 2.4, 0.0], max: [6.0, 4.8, 2.5]}
  - {id: c4, min: [0.0, 2.4, 0.0], max: [3.0, 4.8, 2.5]}
manholes:
  - {id: m1, between: [c1, c2], center: [3.0, 1.2, 1.0], width_m: 0.6, height_m: 0.8}
  - {id: m2, between: [c2, c3], center: [4.5, 2.4, 1.0], width_m: 0.6, height_m: 0.8}
  - {id: m3, between: [c3, c4], center: [3.0, 3.6, 1.0], width_m: 0.6, height_m: 0.8}
start: [1.5, 1.2, 1.2]
