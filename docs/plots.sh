#!/usr/bin/env bash
# Regenerates the figures of docs/model.md (docs/img/*.png) from drillhil batch runs.
#   docs/plots.sh            (BUILD=build by default; needs gnuplot-nox)
#   docs/plots.sh rgd-hook   only docs/img/rgd-hook.png
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p docs/img
# rgd-hook: the bit off bottom, the tag, the auto-driller; speeds, then WOB and hook load
"$BUILD/drillhil" batch --preset rgd-hook --csv "$tmp/rgd-hook.csv" 2>/dev/null
gnuplot <<GP
set terminal pngcairo size 900,640 font "sans,10"
set output "docs/img/rgd-hook.png"
set datafile separator ","
set multiplot layout 2,1 title "rgd-hook: 60 rpm imposed, the bit 0.25 m off bottom, auto-driller to 100 kN"
set key top left
set grid
set ylabel "speed [rad/s]"
plot "$tmp/rgd-hook.csv" every 10 using 1:4 with lines lw 1.5 title "top", "" every 10 using 1:5 with lines lw 1.5 title "bit"
set xlabel "t [s]"
set ylabel "force [kN]"
set key center right
plot "$tmp/rgd-hook.csv" every 10 using 1:(\$9/1e3) with lines lw 1 title "WOB", "" every 10 using 1:(\$13/1e3 - 400) with lines lw 1.5 title "hook load - 400 kN"
unset multiplot
GP
[ "${1:-all}" = rgd-hook ] && exit 0
"$BUILD/drillhil" batch --preset seed-lab --csv "$tmp/seed.csv" 2>/dev/null
for p in field-2dof field-lumped field-wave; do
    "$BUILD/drillhil" batch --preset "$p" --duration 60 --csv "$tmp/$p.csv" 2>/dev/null
    "$BUILD/drillhil" batch --preset "$p" --duration 60 --set drive.speed_rpm=250 --csv "$tmp/$p-250.csv" 2>/dev/null
done
plot() {   # plot OUT TITLE CSV [CSV2 TITLE2]
    gnuplot <<GP
set terminal pngcairo size 900,420 font "sans,10"
set output "$1"
set datafile separator ","
set key top left
set title "$2"
set xlabel "t [s]"
set ylabel "speed [rad/s]"
set grid
plot "$3" every 10 using 1:4 with lines lw 1.5 title "top", "$3" every 10 using 1:5 with lines lw 1.5 title "bit"
GP
}
plot docs/img/seed-lab.png "seed2dof, seed-lab (case 5: T_max 1.2 N.m, T 2 s)" "$tmp/seed.csv"
for p in field-2dof field-lumped field-wave; do
    plot "docs/img/$p-40rpm.png" "$p: stiff PI, 40 rpm, WOB 100 kN (stick-slip)" "$tmp/$p.csv"
    plot "docs/img/$p-250rpm.png" "$p: stiff PI, 250 rpm, WOB 100 kN (no stick-slip)" "$tmp/$p-250.csv"
done
