{canny_low: 20, canny_high: 60, sizes: [[0.6, 0.8], {width_m: 0.5, height_m: 0.7}], seed: 9007199254740992}
