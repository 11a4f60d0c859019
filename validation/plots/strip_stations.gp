# Strip theory's stall-flutter cycles along the span (section 12): alpha's mean +- first harmonic per station.
set terminal pngcairo size 900,600 font ",11"
set datafile separator ","
set output "figures/strip_stations.png"
set title "stall-flutter-strip.toml, 2 + 2 modes, 16 stations: alpha over the cycle along the span (HB-8)"
set xlabel "span fraction xi"
set ylabel "alpha (deg)"
set grid
set key top left
set xrange [0:1]
plot "data/strip_stations.csv" using 1:($2-$3):($2+$3) skip 1 with filledcurves fs transparent solid 0.25 lc rgb "#1f77b4" title "12 m/s: mean +- first harmonic", \
     "data/strip_stations.csv" using 1:2 skip 1 with linespoints pt 7 lc rgb "#1f77b4" title "12 m/s: mean", \
     "data/strip_stations.csv" using 1:($4-$5):($4+$5) skip 1 with filledcurves fs transparent solid 0.25 lc rgb "#d62728" title "14 m/s: mean +- first harmonic", \
     "data/strip_stations.csv" using 1:4 skip 1 with linespoints pt 7 lc rgb "#d62728" title "14 m/s: mean", \
     10 with lines dt 2 lc rgb "black" title "stall angle"
