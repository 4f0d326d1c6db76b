#!/usr/bin/env bash
# PNG charts of a suite's tables (gnuplot): scripts/bench_plots.sh RESULTS_DIR SUITE
# Reads the <suite>_*.dat files pcl_spinrec_bench writes; writes <suite>_*.png next to them.
set -euo pipefail
dir=$1
suite=$2
command -v gnuplot >/dev/null || { echo "bench_plots: gnuplot not installed" >&2; exit 1; }
cd "$dir"
term='set terminal pngcairo size 1000,560 noenhanced font "sans,10"'
if command -v gnuplot >/dev/null && ! gnuplot -e 'set terminal pngcairo' 2>/dev/null; then
  term='set terminal png size 1000,560 noenhanced'
fi
if [ "$suite" = generalization ]; then
  for split in tuning evaluation; do
    f="generalization_pr_${split}.dat"
    [ -s "$f" ] || continue
    blocks=$(grep -c '^recall ' "$f")
    gnuplot <<GP
$term
set output "generalization_pr_${split}.png"
set title "generalization, ${split} split: precision vs recall over each method's instance score"
set xlabel "recall"
set ylabel "precision"
set xrange [0:1]
set yrange [0:1.05]
set key bottom left
plot for [i=0:${blocks}-1] "$f" index i using 1:2 with steps lw 2 title columnheader(2)
GP
  done
fi
if [ -s "${suite}_time.dat" ] && [ "$suite" != components ]; then
  cols=$(head -1 "${suite}_time.dat" | wc -w)
  gnuplot <<GP
$term
set output "${suite}_time.png"
set title "${suite}: median wall time per case and method (log scale; missing bar = time-out / not run)"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set logscale y
# Bars start at the bottom of the range: below the fastest row, so that none is hidden.
set yrange [0.05:*]
set ylabel "seconds"
set xtics rotate by -30
set key top left
set datafile missing "?"
plot for [i=2:${cols}] "${suite}_time.dat" using i:xtic(1) title columnheader(i)
GP
fi
if [ -s "${suite}_stages.dat" ] && [ "$(wc -l < "${suite}_stages.dat")" -gt 1 ]; then
  cols=$(head -1 "${suite}_stages.dat" | awk '{print NF}')
  gnuplot <<GP
$term
set output "${suite}_stages.png"
set title "${suite}: time per stage of our pipeline (median)"
set style data histograms
set style histogram rowstacked
set style fill solid 0.8 border -1
set boxwidth 0.6
set ylabel "seconds"
set xtics rotate by -30
set key outside right
plot for [i=2:${cols}] "${suite}_stages.dat" using i:xtic(1) title columnheader(i)
GP
fi
if [ "$suite" = paper_table2 ] && [ -s paper_table2_distance.dat ]; then
  gnuplot <<GP
$term
set output "paper_table2_correspondences.png"
set title "Correct correspondences to the device vs distance"
set xlabel "distance (m)"
set ylabel "correspondences"
set key top right
plot "paper_table2_distance.dat" using 1:2 with linespoints title "paper, before sampling", \
     "" using 1:3 with linespoints title "paper, after sampling", \
     "" using 1:4 with linespoints lw 2 title "ours, without sampling (correct)", \
     "" using 1:5 with linespoints lw 2 title "ours, with sampling (correct)"
GP
fi
# (Not ${suite}_*.png: real_*.png would list the real_bunny suites' plots too.)
ls "${suite}"_{time,stages,correspondences}.png 2>/dev/null | sed 's/^/bench_plots: wrote /' >&2 || true
