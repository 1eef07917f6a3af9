# brainsmall.den (MRI head, u8): background and noise below 30 transparent, tissue
# ramps from faint dark red to opaque white.
0   0 0 0  0
30  0.4 0.1 0.05 0
60  0.8 0.3 0.1 0.03
100 1 0.7 0.4 0.2
160 1 1 1  0.8
255 1 1 1  0.8
