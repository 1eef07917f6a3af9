# Cranium CT, windowed -1000..2000 HU to u8 (u8 = 255 (HU+1000)/3000): air transparent,
# skin/soft tissue (u8 ~85..100, HU 0..180) faint, bone (u8 >= 110, HU >= 290) to opaque.
0   0 0 0  0
82  0.9 0.6 0.5 0
90  0.9 0.6 0.5 0.02
104 0.9 0.7 0.6 0.02
112 1 0.95 0.85 0.2
160 1 1 0.95 0.7
255 1 1 1  0.9
