min_contour_pixels: 1.5
