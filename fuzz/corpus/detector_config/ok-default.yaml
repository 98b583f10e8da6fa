image_min_range_m: 0.29999999999999999
image_max_range_m: 20
canny_low: 20
canny_high: 60
close_edge_gaps: true
wrap: automatic
min_contour_pixels: 16
max_contour_pixels: 20000
min_rim_points: 20
plane_distance_m: 0.10000000000000001
min_inlier_fraction: 0.59999999999999998
max_plane_rms_m: 0.040000000000000001
refit_plane_to_windows: true
ransac_max_iterations: 200
seed: 1
sizes:
  - [0.59999999999999998, 0.80000000000000004]
  - [0.5, 0.69999999999999996]
  - [0.59999999999999998, 1.2]
  - [0.59999999999999998, 1.3]
size_tolerance_m: 0.10000000000000001
max_thickness_m: 0.25
refine_edges: true
require_open_behind: true
min_depth_behind_m: 0.40000000000000002
min_open_fraction: 0.59999999999999998
min_open_pixels: 3
duplicate_radius_m: 0.29999999999999999
keep_contour_pixels: true
