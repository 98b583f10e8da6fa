# SPDX-License-Identifier: GPL-3.0-or-later
# False-positive checks: one 3.0 x 3.6 x 2.5 m compartment without any manhole, with flat-bar stiffeners on
# every wall, a deck girder and four blind manhole-shaped recesses (three in walls, one in the floor), none
# of which may be detected. Used by the detector's tests, benchmark and quality table (docs/detector.md).
version: 1
name: manhole-free
plate_thickness_m: 0.012
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.6, 2.5]}
obstacles:
  - {id: south-bar, min: [0.0, 0.0, 1.80], max: [3.0, 0.10, 1.86]}
  - {id: north-bar-high, min: [0.0, 3.50, 1.80], max: [3.0, 3.6, 1.86]}
  - {id: north-bar-low, min: [0.0, 3.50, 0.90], max: [3.0, 3.6, 0.96]}
  - {id: west-bar-1, min: [0.0, 0.60, 0.0], max: [0.10, 0.66, 2.5]}
  - {id: west-bar-2, min: [0.0, 2.94, 0.0], max: [0.10, 3.0, 2.5]}
  - {id: east-bar-1, min: [2.90, 0.60, 0.0], max: [3.0, 0.66, 2.5]}
  - {id: east-bar-2, min: [2.90, 2.80, 0.0], max: [3.0, 2.86, 2.5]}
  - {id: deck-girder, min: [0.0, 0.0, 2.38], max: [3.0, 0.2, 2.5]}
recesses:
  - {id: r1, compartment: c1, center: [3.0, 1.7, 1.0], normal: [-1, 0, 0], width_m: 0.6, height_m: 0.8, depth_m: 0.15}
  - {id: r2, compartment: c1, center: [1.5, 0.0, 1.0], normal: [0, 1, 0], width_m: 0.6, height_m: 0.8, depth_m: 0.30, corner_radius_m: 0.1}
  - {id: r3, compartment: c1, center: [0.0, 1.8, 1.1], normal: [1, 0, 0], width_m: 0.6, height_m: 1.2, depth_m: 0.2}
  - {id: r4, compartment: c1, center: [1.5, 1.8, 0.0], normal: [0, 0, 1], width_m: 0.6, height_m: 0.8, depth_m: 0.1}
start: [1.5, 1.8, 1.2]
