# SPDX-License-Identifier: GPL-3.0-or-later
# Paper experiment 1: four 3.0 x 3.6 x 2.5 m compartments in a line along x, joined by three
# 0.6 x 0.8 m manholes on one line. The robot starts in c1 facing the first manhole (+x).
version: 1
name: straight
plate_thickness_m: 0.01
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.6, 2.5]}
  - {id: c2, min: [3.0, 0.0, 0.0], max: [6.0, 3.6, 2.5]}
  - {id: c3, min: [6.0, 0.0, 0.0], max: [9.0, 3.6, 2.5]}
  - {id: c4, min: [9.0, 0.0, 0.0], max: [12.0, 3.6, 2.5]}
manholes:
  - {id: m1, between: [c1, c2], center: [3.0, 1.8, 1.0], width_m: 0.6, height_m: 0.8}
  - {id: m2, between: [c2, c3], center: [6.0, 1.8, 1.0], width_m: 0.6, height_m: 0.8}
  - {id: m3, between: [c3, c4], center: [9.0, 1.8, 1.0], width_m: 0.6, height_m: 0.8}
start: [1.0, 1.8, 1.2]
