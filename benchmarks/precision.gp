# Work against precision (benchmarks/results/precision.csv, written by
# emgyro_bench): for each scene, the error against the RK4 truth versus the
# wall time of the run, one line per engine (steps from coarse to fine).
# Left: max over the run of the world-frame symmetry axis angle error;
# right: max over the run of |w_body error| (docs/physics.md section 8). The first
# and last point of each line (its coarsest and finest step) carry their h.
# Usage: gnuplot -e "csv='precision.csv'; png='precision.png'; engines='rk4 ode'; machine='...'" precision.gp
if (!exists("csv")) csv = 'benchmarks/results/precision.csv'
if (!exists("png")) png = 'benchmarks/results/precision.png'
if (!exists("engines")) engines = 'rk4 averaged ode ode-quick ode-accurate ode-quick-accurate bullet bullet-accurate mujoco-euler mujoco-implicit mujoco-rk4'
if (!exists("machine")) machine = ''
set datafile separator ','
set terminal pngcairo size 1600,1000 enhanced font 'sans,10'
set output png
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set grid
set key outside right top  # beside each panel: inside, it covered the fast engines' points
set xlabel 'wall time of the run to t_{end} [s]'
scenes = 'lagrange-top lorentz-strong'
# column numbers in precision.csv
c_scene = 1; c_engine = 2; c_h = 3; c_wall = 6; c_axis = 10; c_w = 11
ne = words(engines)
array hmin[ne]
array hmax[ne]
# the label of a point: its step h, on the coarsest and finest point of a line only
hlabel(i) = (column(c_h) == hmin[i] || column(c_h) == hmax[i]) ? sprintf('h=%g', column(c_h)) : ''
# a colour and a point type of its own for each engine (12 colours, then they repeat with other points)
array pal[12] = ['#1f77b4', '#2ca02c', '#ff7f0e', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#000000', '#7f7f7f', '#ff9896']
col(i) = pal[(i - 1) % 12 + 1]
ptype(i) = word('7 5 9 11 13 15 4 6 8 10 12 14', (i - 1) % 12 + 1) + 0
in_line(s, i) = strcol(c_scene) eq s && strcol(c_engine) eq word(engines, i)
set multiplot layout 2,2 title 'emgyro: error against RK4 truth vs wall time (one point per step size h; '.machine.')'
do for [s in scenes] {
  # each line's coarsest and finest h (an engine absent from the file: none)
  do for [i = 1:ne] {
    undefine STATS_*
    stats csv every ::1 using (in_line(s, i) ? column(c_h) : NaN) nooutput
    hmin[i] = exists("STATS_min") ? STATS_min : NaN
    hmax[i] = exists("STATS_max") ? STATS_max : NaN
  }
  set title s.': max world-frame axis error'
  set ylabel 'max axis error [rad]'
  plot for [i = 1:ne] csv every ::1 using (in_line(s, i) ? column(c_wall) : NaN):(column(c_axis)) \
       with linespoints lw 2 pt ptype(i) ps 1.2 lc rgb col(i) title word(engines, i), \
       for [i = 1:ne] csv every ::1 using (in_line(s, i) ? column(c_wall) : NaN):(column(c_axis)):(hlabel(i)) \
       with labels offset char 0, char (i % 2 ? 0.8 : -0.8) font ',8' tc rgb col(i) notitle
  set title s.': max body angular velocity error'
  set ylabel 'max |w_{body} error| [rad/s]'
  plot for [i = 1:ne] csv every ::1 using (in_line(s, i) ? column(c_wall) : NaN):(column(c_w)) \
       with linespoints lw 2 pt ptype(i) ps 1.2 lc rgb col(i) title word(engines, i), \
       for [i = 1:ne] csv every ::1 using (in_line(s, i) ? column(c_wall) : NaN):(column(c_w)):(hlabel(i)) \
       with labels offset char 0, char (i % 2 ? 0.8 : -0.8) font ',8' tc rgb col(i) notitle
}
unset multiplot
