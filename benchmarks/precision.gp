# Work against precision (benchmarks/results/precision.csv, written by
# emgyro_bench): for each scene, the error against the RK4 truth versus the
# wall time of the run, one line per engine (steps from coarse to fine).
# Left: max over the run of the world-frame symmetry axis angle error;
# right: max over the run of |w_body error| (docs/physics.md section 8). Each
# line runs from its coarsest step (left) to its finest (right) and is named
# once, at its finest point (no key beside each panel: the panels get the
# width).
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
unset key  # each line is named at its end, in the room right of the data
set offsets 0, graph 0.12, 0, 0
set xlabel 'wall time of the run to t_{end} [s]'
scenes = 'lagrange-top lorentz-strong'
# column numbers in precision.csv
c_scene = 1; c_engine = 2; c_h = 3; c_wall = 6; c_axis = 10; c_w = 11
ne = words(engines)
array hmin[ne]
# each line's finest point in the panel being drawn, and its name's height
array xend[ne]
array yend[ne]
# lines ending together (ode and ode-quick, the accurate pair) would write
# their names over each other: the names go up in order of the ends' height,
# each at least `gap` decades above the one below
gap = 0.45
rank(i) = sum [j = 1:ne] ((yend[j] < yend[i] || (yend[j] == yend[i] && j < i)) ? 1 : 0)
# a colour and a point type of its own for each engine (12 colours, then they repeat with other points)
array pal[12] = ['#1f77b4', '#2ca02c', '#ff7f0e', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#000000', '#7f7f7f', '#ff9896']
col(i) = pal[(i - 1) % 12 + 1]
ptype(i) = word('7 5 9 11 13 15 4 6 8 10 12 14', (i - 1) % 12 + 1) + 0
in_line(s, i) = strcol(c_scene) eq s && strcol(c_engine) eq word(engines, i)
set multiplot layout 2,2 title 'emgyro: error against RK4 truth vs wall time (one point per step size h, halved from left to right; each line named at its finest h; '.machine.')'
do for [s in scenes] {
  # each line's finest h (an engine absent from the file: none)
  do for [i = 1:ne] {
    undefine STATS_*
    stats csv every ::1 using (in_line(s, i) ? column(c_h) : NaN) nooutput
    hmin[i] = exists("STATS_min") ? STATS_min : NaN
  }
  do for [p = 1:2] {
    c_y = p == 1 ? c_axis : c_w
    set title s.(p == 1 ? ': max world-frame axis error' : ': max body angular velocity error')
    set ylabel (p == 1 ? 'max axis error [rad]' : 'max |w_{body} error| [rad/s]')
    # the names, once per line, right of its finest point
    do for [i = 1:ne] {
      undefine STATS_*
      stats csv every ::1 using (in_line(s, i) && column(c_h) == hmin[i] ? column(c_wall) : NaN) nooutput
      xend[i] = exists("STATS_max") ? STATS_max : NaN
      undefine STATS_*
      stats csv every ::1 using (in_line(s, i) && column(c_h) == hmin[i] ? column(c_y) : NaN) nooutput
      yend[i] = exists("STATS_max") ? STATS_max : NaN
    }
    unset label
    below = -1e300
    do for [r = 0:ne - 1] {
      do for [i = 1:ne] {
        if (rank(i) == r && yend[i] > 0) {
          at = log10(yend[i]) < below + gap ? below + gap : log10(yend[i])
          below = at
          set label i word(engines, i) at xend[i] * 1.3, 10**at left font ',9' tc rgb col(i) front
        }
      }
    }
    plot for [i = 1:ne] csv every ::1 using (in_line(s, i) ? column(c_wall) : NaN):(column(c_y)) \
         with linespoints lw 2 pt ptype(i) ps 1.2 lc rgb col(i) notitle
  }
}
unset multiplot
