# SPDX-License-Identifier: GPL-3.0-or-later
# Ablation studies: one wall (x = 4) with one 0.6 x 0.8 m manhole between two 4 x 4 x 3 m compartments,
# nothing else. The robot starts 2 m in front of the manhole, level with its centre.
version: 1
name: single-manhole
plate_thickness_m: 0.01
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [4.0, 4.0, 3.0]}
  - {id: c2, min: [4.0, 0.0, 0.0], max: [8.0, 4.0, 3.0]}
manholes:
  - {id: m1, between: [c1, c2], center: [4.0, 2.0, 1.2], width_m: 0.6, height_m: 0.8}
start: [2.0, 2.0, 1.2]
