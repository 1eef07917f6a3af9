# growth.gp - error growth of the fixed-point core (make stress-growth; dir = the build dir).
# Max |error| (LSB of 2^-16) against the closed form of a constant-density box, vs samples per
# ray (uniform scheme) or cells per ray (cell scheme), one colour per opacity level; grey: the
# bound the campaign asserts for the same ray (bounds.c); dashed: the predicted worst-case slope.
if (!exists("dir")) dir = "build/stress"
set terminal pngcairo size 1100,750 noenhanced
set output dir."/growth.png"
set logscale xy
set format x "10^{%T}"
set xlabel "samples per ray (uniform) / cells per ray (cell)"
set ylabel "max |error| vs closed form (LSB of 2^-16; 257 LSB16 = 1 LSB8)"
set title "qvr fixed point: error growth along a ray (constant-density box, 16 rays x 4 channels per point)"
set key top left box opaque
set grid
set yrange [0.003:20000]
alphas = "1.06812e-04 0.00100708 0.00999451 0.100006 0.5 0.899994 0.999985"
sel(a, s) = (strcol(1) eq s && abs($5 - a) < 1e-5 * a)
plot dir."/growth.dat" using (strcol(1) eq "uniform" ? $4 : 1/0):9 with points pt 1 ps 0.6 lc rgb "gray60" title "bound asserted (uniform)", \
     dir."/growth.dat" using (strcol(1) eq "cell" ? $4 : 1/0):9 with points pt 2 ps 0.6 lc rgb "gray30" title "bound asserted (cell)", \
     for [i=1:words(alphas)] dir."/growth.dat" \
        using (sel(word(alphas, i) + 0, "uniform") ? $4 : 1/0):($7 > 0.003 ? $7 : 0.003) \
        with points pt 7 ps 1.1 lc i title "uniform, opacity/unit ".word(alphas, i), \
     for [i=1:words(alphas)] dir."/growth.dat" \
        using (sel(word(alphas, i) + 0, "cell") ? $4 : 1/0):($7 > 0.003 ? $7 : 0.003) \
        with points pt 9 ps 1.4 lc i title "cell, opacity/unit ".word(alphas, i), \
     1 + x * 6.5e-4 with lines lw 2 dt 1 lc rgb "black" title "observed envelope 1 + 6.5e-4 n", \
     0.5 + x * 65535.0 * (1.0/2**26 + 6.0/2**31) with lines dt 2 lc rgb "black" title "predicted worst case 0.5 + (2^-26 + 6*2^-31) n (x65535)"
