wrap: no_wrap
canny_low: 10
canny_high: 30
sizes:
  - [0.6, 0.8]
  - {width_m: 0.45, height_m: 0.6}
refine_edges: false
seed: 7
