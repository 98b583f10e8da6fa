# SPDX-License-Identifier: GPL-3.0-or-later
# A deck manhole with a pipe run 0.55 m over it in the compartment above (issue 26's first finding):
# c1 at floor level (6 m long), c2 on top of its east half, joined by m1 in the deck at z = 2.5. The pipe (0.2 m square,
# along y) crosses straight over the opening, its underside 0.55 m above the plate: a robot flying the
# straight traversal to ℓ = 1 m beyond would hit it. Seen from the side at 30°, through the opening,
# the column over it is outside a level OS0's ±45° beams: no return is not "free". The mission must
# refuse m1 (blocked, beyond not observed or occupied) and land with c2 not visited, never fly it.
version: 1
name: deck-pipe
plate_thickness_m: 0.012
compartments:
  - {id: c1, min: [0.0, 0.0, 0.0], max: [6.0, 3.6, 2.5]}
  - {id: c2, min: [3.0, 0.0, 2.5], max: [6.0, 3.6, 5.0]}
manholes:
  - {id: m1, between: [c1, c2], center: [4.5, 1.8, 2.5], width_m: 0.6, height_m: 0.8, corner_radius_m: 0.1}
obstacles:
  - {id: c2-pipe-over-m1, min: [4.4, 0.0, 3.05], max: [4.6, 3.6, 3.25]}
  - {id: c1-south-bar, min: [0.0, 0.0, 1.80], max: [6.0, 0.10, 1.86]}
  - {id: c1-north-bar, min: [0.0, 3.50, 1.80], max: [6.0, 3.6, 1.86]}
start: [1.0, 1.0, 1.2]
