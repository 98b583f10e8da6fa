plane_distance_m: *b
