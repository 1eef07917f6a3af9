# growth.gp - error growth of the fixed-point core (make stress-growth; dir= the build dir).
# Max error (LSB of 2^-16) against the closed form of a constant-density box, vs samples per ray,
# one curve per opacity level; the dashed lines are the bounds the campaign asserts.
if (!exists("dir")) dir = "build/stress"
set terminal pngcairo size 1000,700 noenhanced
set output dir."/growth.png"
set logscale xy
set xlabel "samples per ray (uniform scheme) / cells (cell scheme)"
set ylabel "max |error| (LSB of 2^-16)"
set title "qvr fixed point vs closed form: error growth (constant-density box)"
set key outside right
set grid
alphas = "1.06812e-04 0.00100708 0.00999451 0.100006 0.5 0.899994 0.999985"
plot for [i=1:words(alphas)] dir."/growth.dat" \
        using ($4 > 0 && strcol(1) eq "uniform" && abs($5 - word(alphas, i) + 0) < 1e-6 * (word(alphas, i) + 0) ? $4 : 1/0):($7 > 0 ? $7 : 0.01) \
        with linespoints title "uniform, opacity ".word(alphas, i), \
     for [i=1:words(alphas)] dir."/growth.dat" \
        using (strcol(1) eq "cell" && abs($5 - word(alphas, i) + 0) < 1e-6 * (word(alphas, i) + 0) ? $4 : 1/0):($7 > 0 ? $7 : 0.01) \
        with points pt 7 title "cell, opacity ".word(alphas, i), \
     dir."/growth.dat" using (strcol(1) eq "uniform" ? $4 : 1/0):9 with points pt 1 lc rgb "gray" title "bound (uniform)", \
     x / 1024.0 with lines dt 2 lc rgb "black" title "n * 2^-10 (tau truncation, predicted slope)"
