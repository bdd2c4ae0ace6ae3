# areq learning curves (docs/viewer.md), written by `areq plot`. To re-style, edit and
# run `gnuplot paper_1p5M_seed0.gp` in this folder, or
# gnuplot -e 'outfile="other.png"' paper_1p5M_seed0.gp
if (!exists("outfile")) outfile = "paper_1p5M_seed0.png"
if (!exists("datafile")) datafile = "paper_1p5M_seed0.dat"
set terminal pngcairo size 1160,460 noenhanced font "DejaVu Sans,10"
set output outfile
set grid lc rgb "#dddddd"
set key below maxcols 3
set bmargin 8
set format x "%.1s%c"
set autoscale xfix
set xlabel "t_env (env steps)"
set style fill transparent solid 0.2 noborder
set multiplot layout 1,2 title "default scenario, seed 0, 1.5M env steps"

# test_goals_found_mean
set title "Test goals found (mean)"
set ylabel "goals found"
set yrange [0:*]
plot datafile index 0 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#1f77b4" notitle, \
     datafile index 0 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#1f77b4" title "areq (1 run)", \
     datafile index 1 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#ff7f0e" notitle, \
     datafile index 1 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#ff7f0e" title "areq_wo_re (1 run)"

# test_success_rate
set title "Test success rate"
set ylabel "success rate"
set yrange [-0.02:1.02]
plot datafile index 2 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#1f77b4" notitle, \
     datafile index 2 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#1f77b4" title "areq (1 run)", \
     datafile index 3 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#ff7f0e" notitle, \
     datafile index 3 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#ff7f0e" title "areq_wo_re (1 run)", \
     1 with lines lw 1.5 dt 2 lc rgb "#333333" title "planner = 1", \
     0.75 with lines lw 1.5 dt 3 lc rgb "#333333" title "greedy = 0.75"
unset multiplot
set output
