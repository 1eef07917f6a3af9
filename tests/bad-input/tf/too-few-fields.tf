# a ramp missing its alpha on line 2
0 0 0 0 0
128 0.5 0.5 0.5
