set terminal pngcairo size 1100,700 font ",11"
set output "figures/bifurcation.png"
set datafile separator ","
stable(s, y) = (s == 1 ? y : 1/0)
unstable(s, y) = (s == 0 ? y : 1/0)
set multiplot
set xlabel "airspeed (m/s)"
set ylabel "alpha amplitude at the reference station, first harmonic (deg)"
set grid
set key top left
set xrange [8:18]
set yrange [0:*]
set title "stall-flutter-lco.toml at three root angles: HB-16 branches (solid stable, dashed unstable) and time domain"
set label 1 "branches start at the static stall-onset speeds; static divergence (21.8 m/s) and linear flutter (22.8 m/s) are beyond the axis" at graph 0.02, graph 0.03 font ",9"
set object 1 rect from 16.8,3.8 to 17.15,4.6 fs empty border lc rgb "#777777"
plot for [t in "6 7 8"] sprintf("data/bifurcation_%sdeg_hb.csv", t) using 1:(stable($5, $2)) skip 1 with lines lw 2 lc (t+0) title sprintf("%s deg, stable", t), \
     for [t in "6 7 8"] sprintf("data/bifurcation_%sdeg_hb.csv", t) using 1:(unstable($5, $2)) skip 1 with lines lw 2 dt 2 lc (t+0) title sprintf("%s deg, unstable", t), \
     for [t in "6 7 8"] sprintf("data/bifurcation_%sdeg_td.csv", t) using 1:2 skip 1 with points pt 7 ps 1.2 lc (t+0) title sprintf("%s deg, time domain", t), \
     "data/bifurcation_6deg_isola.csv" using 1:(stable($5, $2)) skip 1 with lines lw 2 lc rgb "#9467bd" title "6 deg isola (HB-32)", \
     "data/bifurcation_6deg_isola.csv" using 1:(unstable($5, $2)) skip 1 with lines lw 2 dt 2 lc rgb "#9467bd" notitle
# Inset, in the empty upper middle: the isola of the 6 deg wing beside its main branch's unstable top.
unset object 1
unset label 1
set origin 0.27, 0.62
set size 0.32, 0.32
set title "6 deg, 16.8 to 17.15 m/s" font ",10"
set xlabel "" 
set ylabel ""
set xrange [16.8:17.15]
set yrange [3.8:4.6]
set xtics 0.1 font ",9"
set ytics 0.2 font ",9"
unset key
set object 2 rect from screen 0.285, 0.635 to screen 0.585, 0.925 behind fillcolor rgb "white" fillstyle solid 1.0 border lc rgb "#777777"
plot "data/bifurcation_6deg_hb.csv" using 1:(stable($5, $2)) skip 1 with lines lw 2 lc 6, \
     "data/bifurcation_6deg_hb.csv" using 1:(unstable($5, $2)) skip 1 with lines lw 2 dt 2 lc 6, \
     "data/bifurcation_6deg_isola.csv" using 1:(stable($5, $2)) skip 1 with lines lw 2 lc rgb "#9467bd", \
     "data/bifurcation_6deg_isola.csv" using 1:(unstable($5, $2)) skip 1 with lines lw 2 dt 2 lc rgb "#9467bd", \
     "data/bifurcation_6deg_td.csv" using 1:2 skip 1 with points pt 7 ps 1.2 lc 6
unset multiplot
