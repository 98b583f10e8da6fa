canny_low: 100
canny_high: 10
