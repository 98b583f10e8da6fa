plane_distance_m: .nan
