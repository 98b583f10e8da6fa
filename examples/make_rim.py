#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes examples/rim.xyz: the rim of a 0.6 x 0.8 m manhole in a plate 1.5 m in front of the sensor,
turned 20 deg in azimuth, range noise sigma 1 cm, plus a few returns seen through the opening on a
wall 1.5 m behind the plate (the outliers Algorithm 1 removes with d_thp). Deterministic (seed 2)."""
import math
import random

random.seed(2)
W, H, D, YAW = 0.6, 0.8, 1.5, math.radians(20.0)
n_hat = (math.cos(YAW), math.sin(YAW), 0.0)      # plate normal (pointing away from the sensor)
u_hat = (-math.sin(YAW), math.cos(YAW), 0.0)     # horizontal in the plate
centre = tuple(D * c for c in n_hat)

def on_plate(a, b, depth=0.0):
    return tuple(centre[i] + a * u_hat[i] + b * (1.0 if i == 2 else 0.0) + depth * n_hat[i] for i in range(3))

def noisy(p, sigma=0.01):
    r = math.sqrt(sum(c * c for c in p))
    k = (r + random.gauss(0.0, sigma)) / r       # range noise along the ray from the sensor
    return tuple(c * k for c in p)

pts = []
per_side = {"w": 24, "h": 32}
for i in range(per_side["w"]):
    a = -W / 2 + W * (i + 0.5) / per_side["w"]
    pts += [noisy(on_plate(a, -H / 2)), noisy(on_plate(a, H / 2))]
for i in range(per_side["h"]):
    b = -H / 2 + H * (i + 0.5) / per_side["h"]
    pts += [noisy(on_plate(-W / 2, b)), noisy(on_plate(W / 2, b))]
for _ in range(4):                                # through the opening, on the wall behind
    pts.append(noisy(on_plate(random.uniform(-0.25, 0.25), random.uniform(-0.35, 0.35), depth=1.5)))

with open("rim.xyz", "w") as f:
    f.write("# x y z [m], sensor frame: 0.6 x 0.8 m manhole rim at 1.5 m, yaw 20 deg, sigma 1 cm, 4 returns behind\n")
    for p in pts:
        f.write("%.6f %.6f %.6f\n" % p)
