# SPDX-License-Identifier: GPL-3.0-or-later
# A ballast tank as flown: flat-bar stiffeners on every wall, a floor pipe and a deck girder, a blind
# recess (must NOT be detected), rounded manholes including a wide 1.2 x 0.6 m one, and a deck manhole
# up into c3. Layout (x along the tank): c1 | c2 | c4 at floor level, c3 on top of c2.
version: 1
name: realistic
plate_thickness_m: 0.012
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.6, 2.5]}
  - {id: c2, min: [3.0, 0.0, 0.0], max: [6.0, 3.6, 2.5]}
  - {id: c3, min: [3.0, 0.0, 2.5], max: [6.0, 3.6, 5.0]}
  - {id: c4, min: [6.0, 0.0, 0.0], max: [9.0, 3.6, 2.5]}
manholes:
  - {id: m1, between: [c1, c2], center: [3.0, 1.8, 1.0], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
  - {id: m2, between: [c2, c4], center: [6.0, 1.8, 1.2], width_m: 1.2, height_m: 0.6, corner_radius_m: 0.15}
  - {id: m3, between: [c2, c3], center: [4.5, 2.4, 2.5], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
obstacles:
  # c1: horizontal flat bars on the side shells, vertical ones on the end walls
  - {id: c1-south-bar, min: [0.0, 0.0, 1.80], max: [3.0, 0.10, 1.86]}
  - {id: c1-north-bar, min: [0.0, 3.50, 1.80], max: [3.0, 3.6, 1.86]}
  - {id: c1-west-bar-1, min: [0.0, 0.60, 0.0], max: [0.10, 0.66, 2.5]}
  - {id: c1-west-bar-2, min: [0.0, 2.94, 0.0], max: [0.10, 3.0, 2.5]}
  - {id: c1-east-bar, min: [2.90, 0.60, 0.0], max: [3.0, 0.66, 2.5]}
  # c2: the same, a deck girder along y and a pipe run on the floor
  - {id: c2-south-bar, min: [3.0, 0.0, 1.80], max: [6.0, 0.10, 1.86]}
  - {id: c2-north-bar, min: [3.0, 3.50, 1.80], max: [6.0, 3.6, 1.86]}
  - {id: c2-west-bar, min: [3.0, 0.60, 0.0], max: [3.10, 0.66, 2.5]}
  - {id: c2-east-bar, min: [5.90, 0.30, 0.0], max: [6.0, 0.36, 2.5]}
  - {id: c2-deck-girder, min: [3.55, 0.0, 2.38], max: [3.65, 3.6, 2.5]}
  - {id: c2-pipe, min: [3.0, 3.0, 0.0], max: [6.0, 3.2, 0.2]}
  # c3
  - {id: c3-south-bar, min: [3.0, 0.0, 4.0], max: [6.0, 0.10, 4.06]}
  - {id: c3-north-bar, min: [3.0, 3.50, 4.0], max: [6.0, 3.6, 4.06]}
  - {id: c3-west-bar, min: [3.0, 0.60, 2.5], max: [3.10, 0.66, 5.0]}
  - {id: c3-east-bar, min: [5.90, 0.60, 2.5], max: [6.0, 0.66, 5.0]}
  # c4
  - {id: c4-south-bar, min: [6.0, 0.0, 1.80], max: [9.0, 0.10, 1.86]}
  - {id: c4-north-bar, min: [6.0, 3.50, 1.80], max: [9.0, 3.6, 1.86]}
  - {id: c4-west-bar, min: [6.0, 0.60, 0.0], max: [6.10, 0.66, 2.5]}
  - {id: c4-east-bar-1, min: [8.90, 0.60, 0.0], max: [9.0, 0.66, 2.5]}
  - {id: c4-east-bar-2, min: [8.90, 2.94, 0.0], max: [9.0, 3.0, 2.5]}
recesses:
  - {id: r1, compartment: c1, center: [1.5, 0.0, 1.0], normal: [0, 1, 0], width_m: 0.6, height_m: 0.8,
     depth_m: 0.15, corner_radius_m: 0.1}
start: [1.5, 1.8, 1.2]
