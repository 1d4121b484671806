#!/usr/bin/env bash
# drillhil batch/presets/config end to end: seed-lab rows and case-5 summary, bad input -> exit 2
# with the place named, docs/configuration.md up to date, and bit-identical CSV across runs and
# between -O2 ($BUILD) and -O0 (build-o0) builds.
set -eu
BUILD=${BUILD:-build}
D=$BUILD/drillhil
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$D" batch --help | grep -q -- '--preset' || fail "batch --help"
"$D" presets | grep -q '^field-wave' || fail "presets lists field-wave"
"$D" presets | awk '{ c = length($1) + match(substr($0, length($1) + 1), /[^ ]/); if (NR > 1 && c != col) bad = 1; col = c } END { exit bad }' || fail "presets: the summaries do not line up"

"$D" batch --preset seed-lab --csv "$tmp/seed.csv" 2>"$tmp/summary"
[ "$(head -1 "$tmp/seed.csv")" = "t_s,phi_top_rad,phi_bit_rad,omega_top_rad_s,omega_bit_rad_s,torque_motor_nm,torque_string_nm,torque_bit_nm,wob_n,stuck" ] || fail "CSV header"
[ "$(($(wc -l <"$tmp/seed.csv") - 1))" -eq 2401 ] || fail "seed-lab rows"
grep -q 'top -0.3654..0.3578 rad/s, bit -0.0630..0.0641 rad/s' "$tmp/summary" || fail "case 5 summary: $(cat "$tmp/summary")"

expect2() {   # expect2 NEEDLE ARGS...: exit status 2 and NEEDLE in the message
    local needle=$1 rc=0
    shift
    "$D" batch "$@" 2>"$tmp/err" >/dev/null || rc=$?
    [ $rc -eq 2 ] || fail "exit $rc for $*"
    grep -qF -- "$needle" "$tmp/err" || fail "message for $*: $(cat "$tmp/err")"
}
expect2 "--set sim.dt=1e-2x: sim.dt: '1e-2x' is not a number" --set sim.dt=1e-2x
expect2 "unknown key 'plant.nope'" --set plant.nope=1
expect2 "unknown preset" --preset nope
expect2 "is too large for rk4 on lumped" --preset field-lumped --set sim.dt=0.05
expect2 "drive.source=trace needs drive.trace" --set drive.source=trace
expect2 "drive.trace = $tmp/none.log: No such file" --preset field-2dof --set drive.source=trace --set "drive.trace=$tmp/none.log"
printf '(0.000000) vcan0 101#00\n(0.010000) vcan0 10G#00\n' >"$tmp/bad.log"
expect2 "$tmp/bad.log:2:20:" --preset field-2dof --set drive.source=trace --set "drive.trace=$tmp/bad.log"
printf '[plant]\nj_top = -1\n' >"$tmp/bad.ini"
expect2 "$tmp/bad.ini:2: plant.j_top:" --config "$tmp/bad.ini"

"$D" config --markdown | cmp -s - docs/configuration.md || fail "docs/configuration.md is stale: run make docs"
# Every preset has its column in the table (the list used to stop at 8 presets).
presets=$("$D" presets | awk '{print $1}' | tr '\n' ' ')
header=$("$D" config --markdown | grep -m1 '^| key |' | tr -d '|' | awk '{for (i = 5; i < NF; i++) printf "%s ", $i}')
[ "$presets" = "$header" ] || fail "config columns '$header' are not the presets '$presets'"
"$D" config >/dev/full 2>/dev/null && fail "config to a full device exited 0"

for p in seed-lab field-2dof field-lumped field-wave; do
    "$D" batch --preset "$p" --duration 5 --csv "$tmp/$p.1" 2>/dev/null
    "$D" batch --preset "$p" --duration 5 --csv "$tmp/$p.2" 2>/dev/null
    cmp -s "$tmp/$p.1" "$tmp/$p.2" || fail "$p: two runs differ"
done
if [ ! -x build-o0/drillhil ] || [ -n "$(find src -newer build-o0/drillhil -name '*.[ch]' | head -1)" ]; then
    make -s SAN= BUILD=build-o0 OPT="-O0 -g" build-o0/drillhil >/dev/null   # SAN=: stays plain under make SAN=1 test
fi
for p in seed-lab field-2dof field-lumped field-wave; do
    build-o0/drillhil batch --preset "$p" --duration 5 --csv "$tmp/$p.o0" 2>/dev/null
    cmp "$tmp/$p.1" "$tmp/$p.o0" || fail "$p: -O0 and -O2 differ"
done
echo "ok"
