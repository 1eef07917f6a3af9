# ch2bet (skull-stripped T1 brain, u8, mostly empty): grey matter faint, white matter denser.
0   0 0 0  0
40  0.6 0.4 0.3 0
75  0.9 0.6 0.4 0.02
110 1 0.9 0.8 0.25
140 1 1 1  0.6
255 1 1 1  0.6
