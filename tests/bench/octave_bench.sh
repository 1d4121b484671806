#!/usr/bin/env bash
# octave_bench.sh - octave_ratio of make bench: seed-lab steps/s of the whole drillhil process
# against the seed's MATLAB scheme in GNU Octave (tests/bench/seed2dof.m). BUILD selects the build.
#   drillhil: `drillhil batch --preset seed-lab --duration 24000` (2 400 001 RK4 steps), the
#             process's CPU time (user + sys: the machine is shared), the median of 3 runs;
#   Octave:   seed2dof.m over OCTAVE_S simulated seconds (default 240: 24 001 steps; 24 000 s
#             would take some 5 minutes), the CPU time of its loop (start-up excluded: in
#             Octave's favour), scaled by steps.
# The Octave run's final state must match `drillhil batch --preset seed-lab --duration OCTAVE_S`
# to 1e-9 (relative), or the figure is n/a: a peer that computes something else is no reference.
# The floor: tests/bench/seed_floor.c, the same scheme as one C function (its final state checked to
# equal the batch's bit for bit), timed at 24 000 s; floor_ratio = its steps/s over Octave's.
# Last line: octave_ratio=X (n/a, with the reason on stderr, when it cannot be measured).
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build}
OCT_S=${OCTAVE_S:-240}
DH_S=24000
na() { echo "octave_bench: $1" >&2; echo "octave_ratio=n/a"; exit 0; }

command -v octave-cli > /dev/null || na "octave-cli not found: install the Debian package octave (make bench-deps)"
[ -x /usr/bin/time ] || na "/usr/bin/time not found: install the Debian package time (make deps)"

# Octave 7.3 (Debian 12) prints this line at every exit of a script run; it is not an error of the script.
oct=$(octave-cli --no-init-file --quiet tests/bench/seed2dof.m "$OCT_S" 2> >(grep -v 'ignoring const execution_exception' >&2)) ||
    na "seed2dof.m failed"
echo "$oct"
csv=$("$B/drillhil" batch --preset seed-lab --duration "$OCT_S" --csv - 2> /dev/null) ||
    na "drillhil batch --duration $OCT_S failed"
# the columns by name, with or without their unit suffix (phi_top or phi_top_rad, ...)
err=$(printf '%s\n' "$csv" | sed -n '1p;$p' | awk -F, -v o="$oct" '
    NR == 1 { for (i = 1; i <= NF; i++) head[i] = $i; next }
    { split("phi_top phi_bit omega_top omega_bit", key, " "); worst = 0
      for (k = 1; k <= 4; k++) {
          col = 0
          for (i = 1; i <= NF; i++) if (head[i] == key[k] || index(head[i], key[k] "_") == 1) col = i
          if (!col || !match(o, key[k] "=[^ ]+")) { print "n/a"; exit }
          v = substr(o, RSTART + length(key[k]) + 1, RLENGTH - length(key[k]) - 1) + 0
          r = $col + 0; d = v - r; d = d < 0 ? -d : d; a = r < 0 ? -r : r
          e = d / (a > 1e-12 ? a : 1e-12); if (e > worst) worst = e }
      printf "%.1e", worst }')
[ "$err" != n/a ] && awk -v e="$err" 'BEGIN { exit !(e <= 1e-9) }' ||
    na "Octave's final state after ${OCT_S} s differs from drillhil batch's by $err (relative, > 1e-9)"

# the plain-C floor (seed_floor.c): the same final state bit for bit, or it is no floor of this scheme
floor_ratio=n/a
if [ -x "$B/bench/seed_floor" ]; then
    last=$(printf '%s\n' "$csv" | tail -n 1 | cut -d, -f2-5 | tr , ' ')
    fl=$("$B/bench/seed_floor" "$OCT_S" | sed -E 's/.*phi_top=([^ ]+) phi_bit=([^ ]+) omega_top=([^ ]+) omega_bit=([^ ]+)/\1 \2 \3 \4/')
    if [ "$fl" = "$last" ]; then
        floor_line=$("$B/bench/seed_floor" "$DH_S")
        echo "$floor_line"
        floor_ratio=$(awk -v f="$floor_line" -v o="$oct" 'BEGIN {
            match(f, /steps=[0-9]+/); fn = substr(f, RSTART + 6, RLENGTH - 6) + 0
            match(f, /cpu_s=[0-9.]+/); fc = substr(f, RSTART + 6, RLENGTH - 6) + 0
            match(o, /steps=[0-9]+/); on = substr(o, RSTART + 6, RLENGTH - 6) + 0
            match(o, /cpu_s=[0-9.]+/); oc = substr(o, RSTART + 6, RLENGTH - 6) + 0
            if (fc > 0 && oc > 0) printf "%.4g", (fn / fc) / (on / oc); else print "n/a" }')
    else
        echo "octave_bench: seed_floor's final state ($fl) is not the batch's ($last): no floor" >&2
    fi
fi

cpus=""
for _ in 1 2 3; do
    t=$(/usr/bin/time -f "%U %S" "$B/drillhil" batch --preset seed-lab --duration "$DH_S" 2>&1 > /dev/null) ||
        na "drillhil batch --duration $DH_S failed"
    cpus="$cpus $(echo "$t" | tail -n 1 | awk '{ print $1 + $2 }')"
done
dh_cpu=$(printf '%s\n' $cpus | sort -g | sed -n 2p)
echo "floor_ratio=$floor_ratio"
awk -v o="$oct" -v cpu="$dh_cpu" -v s="$DH_S" -v err="$err" 'BEGIN {
    match(o, /steps=[0-9]+/); on = substr(o, RSTART + 6, RLENGTH - 6) + 0
    match(o, /cpu_s=[0-9.]+/); oc = substr(o, RSTART + 6, RLENGTH - 6) + 0
    dn = s / 0.01 + 1
    if (cpu <= 0 || oc <= 0) { print "octave_bench: a CPU time of 0" > "/dev/stderr"; print "octave_ratio=n/a"; exit }
    printf "drillhil_seed_lab steps=%d cpu_s=%.3f steps_per_s=%.4g\n", dn, cpu, dn / cpu
    printf "octave_seed2dof steps_per_s=%.4g max_rel_err=%s\n", on / oc, err
    printf "octave_ratio=%.4g\n", (dn / cpu) / (on / oc) }'
