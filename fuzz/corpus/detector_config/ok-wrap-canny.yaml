wrap: no_wrap
canny_low: 10
canny_high: 30
