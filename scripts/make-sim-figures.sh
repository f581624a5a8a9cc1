#!/usr/bin/env bash
# Draws the simulator's figures for docs/simulator.md into docs/figures/ with gnuplot:
# heat maps of three passengers' true pressure maps (m50, f05, m95 at 100 deg, empty air-springs)
# and BRD% against air-spring pressure for the same three.
# Usage: scripts/make-sim-figures.sh [PATH/TO/seat-lab]   (default: build/dev/lab/seat-lab)
set -euo pipefail
cd "$(dirname "$0")/.."
lab=${1:-build/dev/lab/seat-lab}
command -v gnuplot >/dev/null || { echo "make-sim-figures: needs gnuplot (apt-get install gnuplot-nox)" >&2; exit 1; }
[[ -x $lab ]] || { echo "make-sim-figures: no seat-lab at $lab (build it first)" >&2; exit 1; }
out=docs/figures
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for p in f05 m50 m95; do
  "$lab" simulate --passenger "$p" --recline 100 --seed 1 --matrix >"$tmp/$p.txt"
  gnuplot <<GP
set terminal pngcairo size 360,560 font ",10" noenhanced
set output "$out/sim-map-$p.png"
set title "$p at 100 deg, air-springs empty: true kPa"
set xrange [-0.5:5.5]; set yrange [11.5:-0.5]
set xtics 1; set ytics ("row 11 (top)" 0, "" 1, "" 2, "" 3, "" 4, "" 5, "" 6, "" 7, "" 8, "" 9, "" 10, "row 0" 11)
set xlabel "column (across)"
set cbrange [0:20]; set cblabel "kPa"
set palette defined (0 "white", 2 "#ffffb2", 6 "#fd8d3c", 12 "#e31a1c", 20 "#800026")
unset key
plot "$tmp/$p.txt" matrix with image, "$tmp/$p.txt" matrix using 1:2:(sprintf("%.1f", \$3)) with labels font ",8"
GP
  "$lab" simulate --passenger "$p" --recline 100 --sweep-kpa 0:6:0.25 >"$tmp/sweep-$p.txt"
done

gnuplot <<GP
set terminal pngcairo size 720,420 font ",10" noenhanced
set output "$out/sim-brd-vs-pressure.png"
set title "BRD% against air-spring gauge pressure (both air-springs), 100 deg recline"
set xlabel "air-spring gauge pressure, kPa"; set ylabel "BRD%"
set grid; set key top right
plot "$tmp/sweep-f05.txt" using 1:2 with linespoints title "f05", \
     "$tmp/sweep-m50.txt" using 1:2 with linespoints title "m50", \
     "$tmp/sweep-m95.txt" using 1:2 with linespoints title "m95"
GP
echo "make-sim-figures: wrote $out/sim-map-{f05,m50,m95}.png and $out/sim-brd-vs-pressure.png"
