# qvr's vtk-ramp preset (issue 2): colour blue at 0, green at 128, red at 255;
# alpha per unit distance 0 up to 80, 0.3 at 160, 0.8 at 255. Used for ml41, ml128, blobs.
0   0 0 1  0
80  0 0.625 0.375 0
128 0 1 0  0.15
160 0.251969 0.748031 0 0.3
255 1 0 0  0.8
