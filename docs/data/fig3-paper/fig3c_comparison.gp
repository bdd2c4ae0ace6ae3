# areq learning curves (docs/viewer.md), written by `areq plot`. To re-style, edit and
# run `gnuplot fig3c_comparison.gp` in this folder, or
# gnuplot -e 'outfile="other.png"' fig3c_comparison.gp
if (!exists("outfile")) outfile = 'fig3c_comparison.png'
if (!exists("datafile")) datafile = 'fig3c_comparison.dat'
set terminal pngcairo size 1160,460 noenhanced font "DejaVu Sans,10"
set output outfile
set grid lc rgb "#dddddd"
set key below maxcols 2
set bmargin 6
set format x "%.1s%c"
set autoscale xfix
set xlabel "t_env (env steps)"
set style fill transparent solid 0.2 noborder
set multiplot layout 1,2 title '(c) comparison (paper)'

# test_goals_found_mean
set title 'Test goals found (mean)'
set ylabel 'goals found'
set yrange [0:*]
plot datafile index 0 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#1f77b4' notitle, \
     datafile index 0 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#1f77b4' title 'areq (3 runs)', \
     datafile index 1 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#ff7f0e' notitle, \
     datafile index 1 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#ff7f0e' title 'qplex (3 runs)', \
     datafile index 2 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#2ca02c' notitle, \
     datafile index 2 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#2ca02c' title 'QMIX (areq_wo_re) (3 runs)', \
     datafile index 3 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#d62728' notitle, \
     datafile index 3 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#d62728' title 'areq_vdn (3 runs)'

# test_success_rate
set title 'Test success rate'
set ylabel 'success rate'
set yrange [-0.02:1.02]
plot datafile index 4 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#1f77b4' notitle, \
     datafile index 4 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#1f77b4' title 'areq (3 runs)', \
     datafile index 5 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#ff7f0e' notitle, \
     datafile index 5 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#ff7f0e' title 'qplex (3 runs)', \
     datafile index 6 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#2ca02c' notitle, \
     datafile index 6 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#2ca02c' title 'QMIX (areq_wo_re) (3 runs)', \
     datafile index 7 using 1:($2-$3):($2+$3) with filledcurves lc rgb '#d62728' notitle, \
     datafile index 7 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb '#d62728' title 'areq_vdn (3 runs)'
unset multiplot
set output
