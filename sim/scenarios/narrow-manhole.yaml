# SPDX-License-Identifier: GPL-3.0-or-later
# Bad input for the mission: three 3.0 x 3.6 x 2.5 m compartments in a line; m1 (0.6 x 0.8 m) lets the
# robot through, m2 (0.32 x 0.5 m) is narrower than the robot (a 0.38 m sphere). A detector configured
# with the 0.32 x 0.5 m size confirms m2; the traversal check must refuse it (blocked, with the measured
# clearance) and the mission ends incomplete with c3 never entered.
version: 1
name: narrow-manhole
plate_thickness_m: 0.01
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [3.0, 3.6, 2.5]}
  - {id: c2, min: [3.0, 0.0, 0.0], max: [6.0, 3.6, 2.5]}
  - {id: c3, min: [6.0, 0.0, 0.0], max: [9.0, 3.6, 2.5]}
manholes:
  - {id: m1, between: [c1, c2], center: [3.0, 1.8, 1.0], width_m: 0.6, height_m: 0.8}
  - {id: m2, between: [c2, c3], center: [6.0, 1.8, 1.0], width_m: 0.32, height_m: 0.5}
start: [1.0, 1.8, 1.2]
