base: &b 0.2
plane_distance_m: *b
refine_edges: off
require_open_behind: no
keep_contour_pixels: false
min_open_pixels: 0
