#!/usr/bin/env bash
# The start beacon (issue 12, finding 4): `drillhil run --clock lockstep` started before drive-fw
# repeats its time-0 frames until the first TD_CMD, and drive-fw started 1.5 s later syncs on it
# (before: it gave up with "no TD_FB within --start-timeout-ms" and the emulator waited for
# ever). Both runs, drive-fw first and emulator first, reach --duration with zero E2E rejects on
# both sides, and their candump traces are the same bytes: the repeats are not traced, and
# drive-fw takes an identical repeat of the last TD_FB as a duplicate (no new data), not as a
# REPEATED fault. The same for `drillhil test` without a controller (its beacon is the same code).
set -u
fail() { echo "FAIL: $*"; exit 1; }
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; rm -rf "$tmp"' EXIT
DUR=2
fw_args=(--iface vcan0 --law ztorque --speed-rpm 60 --lockstep --start-timeout-ms 30000)
emu_args=(run --iface vcan0 --clock lockstep --duration $DUR --timeout 120)

wait_for() {   # file, pattern: at most 30 s of wall time
    for _ in $(seq 300); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
    return 1
}

check_run() {   # name: both exited 0, the summaries show no rejects and no fault
    local n=$1
    grep -q "^drive-fw: summary sent=$((DUR * 100)) received=$((DUR * 100)) duplicates=[0-9]* late=0 rejected=0 stale=0 safe_entries=0 " \
        "$tmp/$n.fw" || fail "$n: drive-fw summary: $(cat "$tmp/$n.fw")"
    grep -q "^drillhil run: sim_time=$DUR.000 s periods=$((DUR * 100)) .* rejected=0 " "$tmp/$n.emu" ||
        fail "$n: emulator summary: $(cat "$tmp/$n.emu")"
    grep -q "^drillhil run: rejected_by dlc=0 crc=0 repeated=0 sequence=0 " "$tmp/$n.emu" ||
        fail "$n: emulator rejects: $(cat "$tmp/$n.emu")"
}

# A: drive-fw first, the emulator when drive-fw says it is up
"$BUILD/drive-fw" "${fw_args[@]}" --duration $DUR >"$tmp/a.fw" 2>&1 &
fw=$!; pids+=($fw)
wait_for "$tmp/a.fw" '^drive-fw: law=' || fail "A: drive-fw did not start: $(cat "$tmp/a.fw")"
rc=0; "$BUILD/drillhil" "${emu_args[@]}" --trace "$tmp/a.log" >"$tmp/a.emu" 2>&1 || rc=$?
rcf=0; wait $fw || rcf=$?
[ $rc -eq 0 ] && [ $rcf -eq 0 ] || fail "A: exit emulator $rc, drive-fw $rcf: $(cat "$tmp/a.emu" "$tmp/a.fw")"
check_run a

# B: the emulator first, drive-fw 1.5 s later
"$BUILD/drillhil" "${emu_args[@]}" --trace "$tmp/b.log" >"$tmp/b.emu" 2>&1 &
emu=$!; pids+=($emu)
sleep 1.5
kill -0 $emu 2>/dev/null || fail "B: the emulator did not wait: $(cat "$tmp/b.emu")"
rcf=0; "$BUILD/drive-fw" "${fw_args[@]}" --duration $DUR >"$tmp/b.fw" 2>&1 || rcf=$?
rc=0; wait $emu || rc=$?
[ $rc -eq 0 ] && [ $rcf -eq 0 ] || fail "B: exit emulator $rc, drive-fw $rcf: $(cat "$tmp/b.emu" "$tmp/b.fw")"
check_run b
reps=$(sed -n 's/^drillhil run: start beacon: the time-0 frames repeated \([0-9]*\) times.*/\1/p' "$tmp/b.emu")
[ -n "$reps" ] && [ "$reps" -ge 5 ] || fail "B: no start beacon in the summary: $(cat "$tmp/b.emu")"
dups=$(sed -n 's/.* duplicates=\([0-9]*\) .*/\1/p' "$tmp/b.fw")

# the same trace, bit for bit except the time stamps (lockstep stamps simulated time: those too)
[ "$(wc -l <"$tmp/a.log")" -gt $((DUR * 200)) ] || fail "A: short trace ($(wc -l <"$tmp/a.log") lines)"
cut -d' ' -f2- "$tmp/a.log" >"$tmp/a.frames"
cut -d' ' -f2- "$tmp/b.log" >"$tmp/b.frames"
cmp -s "$tmp/a.frames" "$tmp/b.frames" || fail "traces differ: $(diff "$tmp/a.frames" "$tmp/b.frames" | head -5)"
cmp -s "$tmp/a.log" "$tmp/b.log" && same=", time stamps included" || same=", time stamps differ"
echo "drillhil run: emulator first: $reps beacon repeats, drive-fw took $dups duplicates; same trace as drive-fw first ($(wc -l <"$tmp/a.log") frames$same)"

# drillhil test without a controller: drive-fw started 1.5 s after the runner, no E2E fault
printf '[scenario]\nname = late\nduration = 1\nsetpoint_rpm = 60\n[check.no_fault]\nfaults = none\n' >"$tmp/late.ini"
"$BUILD/drillhil" test --out "$tmp/out" "$tmp/late.ini" >"$tmp/t.out" 2>&1 &
runner=$!; pids+=($runner)
sleep 1.5
kill -0 $runner 2>/dev/null || fail "drillhil test did not wait: $(cat "$tmp/t.out")"
rcf=0; "$BUILD/drive-fw" "${fw_args[@]}" --duration 1 >"$tmp/t.fw" 2>&1 || rcf=$?
rc=0; wait $runner || rc=$?
[ $rc -eq 0 ] && [ $rcf -eq 0 ] && grep -q '^PASS late/no_fault' "$tmp/t.out" ||
    fail "drillhil test, controller late: exit $rc, drive-fw $rcf: $(cat "$tmp/t.out" "$tmp/t.fw")"
grep -q "^drive-fw: summary sent=100 received=100 duplicates=[0-9]* late=0 rejected=0 stale=0 safe_entries=0 " "$tmp/t.fw" ||
    fail "drillhil test: drive-fw summary: $(cat "$tmp/t.fw")"
echo "PASS start beacon: drive-fw started after the emulator syncs at time 0, no E2E fault, the same trace"
