# The Bristol rig's predicted HB-8 branches against the cycles measured by control-based continuation.
set terminal pngcairo size 900,600 font ",11"
set datafile separator ","
stable(s, y) = (s == 1 ? y : 1/0)
unstable(s, y) = (s == 0 ? y : 1/0)
measured(m, b, y) = (strcol(1) eq m && strcol(2) eq b ? y : 1/0)
set xlabel "wind speed (m/s)"
set ylabel "heave amplitude, first harmonic (m)"
set grid
set key top left
do for [m in "1 2"] {
  if (m eq "1") { set xrange [13:20]; set yrange [0:0.05] } else { set xrange [15:28]; set yrange [0:0.12] }
  set output sprintf("figures/bristol_model_%s.png", m)
  set title sprintf("bristol-rig-model-%s.toml: HB-8 branch (solid stable, dashed unstable) and the measured cycles", m)
  model = sprintf("Model%s", m)
  plot sprintf("data/bristol_model_%s_branch.csv", m) using 1:(stable($5, $2)) skip 1 with lines lw 2 lc rgb "#1f77b4" title "predicted, stable", \
       sprintf("data/bristol_model_%s_branch.csv", m) using 1:(unstable($5, $2)) skip 1 with lines lw 2 dt 2 lc rgb "#1f77b4" title "predicted, unstable", \
       "../data/bristol-flutter-rig-cbc.csv" using 4:(measured(model, "stable", $6)) every ::1 with points pt 7 ps 1.5 lc rgb "#d62728" title "measured, stable", \
       "../data/bristol-flutter-rig-cbc.csv" using 4:(measured(model, "unstable", $6)) every ::1 with points pt 6 ps 1.5 lw 2 lc rgb "#d62728" title "measured, unstable"
}
