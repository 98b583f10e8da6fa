plane_distance_m: &d 0.12
max_thickness_m: *d
require_open_behind: off
