# areq learning curves (docs/viewer.md), written by `areq plot`. To re-style, edit and
# run `gnuplot hints_512.gp` in this folder, or
# gnuplot -e 'outfile="other.png"' hints_512.gp
if (!exists("outfile")) outfile = "hints_512.png"
if (!exists("datafile")) datafile = "hints_512.dat"
set terminal pngcairo size 1160,520 noenhanced font "DejaVu Sans,10"
set output outfile
set grid lc rgb "#dddddd"
set key below maxcols 1
set bmargin 9
set format x "%.1s%c"
set autoscale xfix
set xlabel "t_env (env steps)"
set style fill transparent solid 0.2 noborder
set multiplot layout 1,2 title "Default scenario, test success on 512 episodes per checkpoint (mean, ±1 std over seeds)"

# test_goals_found_mean
set title "Test goals found (mean)"
set ylabel "goals found"
set yrange [0:*]
plot datafile index 0 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#1f77b4" notitle, \
     datafile index 0 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#1f77b4" title "AREQ (areq_tdl) (3 runs)", \
     datafile index 1 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#ff7f0e" notitle, \
     datafile index 1 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#ff7f0e" title "AREQ + map move hints (areq_hints) (3 runs)", \
     datafile index 2 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#2ca02c" notitle, \
     datafile index 2 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#2ca02c" title "AREQ-wo-RE + map move hints (2 runs)", \
     datafile index 3 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#d62728" notitle, \
     datafile index 3 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#d62728" title "AREQ + view move hints (areq_hints_view) (2 runs)"

# test_success_rate
set title "Test success rate"
set ylabel "success rate"
set yrange [-0.02:1.02]
plot datafile index 4 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#1f77b4" notitle, \
     datafile index 4 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#1f77b4" title "AREQ (areq_tdl) (3 runs)", \
     datafile index 5 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#ff7f0e" notitle, \
     datafile index 5 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#ff7f0e" title "AREQ + map move hints (areq_hints) (3 runs)", \
     datafile index 6 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#2ca02c" notitle, \
     datafile index 6 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#2ca02c" title "AREQ-wo-RE + map move hints (2 runs)", \
     datafile index 7 using 1:($2-$3):($2+$3) with filledcurves lc rgb "#d62728" notitle, \
     datafile index 7 using 1:2 with linespoints lw 2 pt 7 ps 0.4 dt 1 lc rgb "#d62728" title "AREQ + view move hints (areq_hints_view) (2 runs)", \
     0.676 with lines lw 1.5 dt 2 lc rgb "#333333" title "greedy = 0.676"
unset multiplot
set output
