#!/usr/bin/env bash
# The feedback-dropout scenario is deterministic (issue 12): drive-fw's feedback timeout is
# counted in periods in lockstep, not in wall-clock ms, and a TD_FB later than --fb-wait-ms
# (1000 ms; 100 ms in the silence) is held over, not a fault (test_drive_fw_late.py). The stock scenario against drive-fw (Z-Torque)
# twice, the second time with two busy loops competing for the guest's one CPU: the same
# verdicts and values, and the same trace. Before, one run at load 15 gave a 46 kN.m spike
# where an unloaded run gave 27.6 (docs/testing.md).
set -u
fail() { echo "FAIL: $*"; exit 1; }
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT   # the busy loops are the only jobs
ctl="$BUILD/drive-fw --iface {iface} --law ztorque --speed-rpm {rpm} --setpoint bus --lockstep --string well-b
 --pipe-od 0.146529 --pipe-id 0.123024 --pipe-length 500 --bha-inertia 317.6 --zt-source torque-sub --kz 0.25
 --speed-ramp 47.75 --auto-reset 20 --start-timeout-ms 30000 --fb-silence-wait-ms 100"
run() {   # name
    local rc=0
    "$BUILD/drillhil" test --out "$tmp/$1" --controller "$(echo $ctl)" tests/scenarios/feedback-dropout.ini \
        >"$tmp/$1.out" 2>&1 || rc=$?
    [ $rc -eq 0 ] || fail "$1: exit $rc: $(cat "$tmp/$1.out")"
    grep '^\(PASS\|FAIL\) ' "$tmp/$1.out" >"$tmp/$1.verdicts"
    [ "$(wc -l <"$tmp/$1.verdicts")" -eq 3 ] || fail "$1: $(cat "$tmp/$1.out")"
}
run quiet
for _ in 1 2; do (while :; do :; done) & done
run loaded
kill $(jobs -p)
# the verdicts (PASS/FAIL of each check) must not depend on the load
cut -d' ' -f1,2 "$tmp/quiet.verdicts" >"$tmp/q"; cut -d' ' -f1,2 "$tmp/loaded.verdicts" >"$tmp/l"
diff -u "$tmp/q" "$tmp/l" || fail "verdicts differ under load"
grep -q 'SAFE STATE at t=2.5' "$tmp/quiet/feedback-dropout/controller.log" ||
    fail "drive-fw did not go safe in the dropout: $(cat "$tmp/quiet/feedback-dropout/controller.log")"
late() { sed -n 's/.* late=\([0-9]*\) .*/\1/p' "$tmp/$1/feedback-dropout/controller.log"; }
lq=$(late quiet); ll=$(late loaded)
# a TD_FB later than --fb-wait-ms is held over (late=N): only then may values and trace differ
if [ "$lq" = 0 ] && [ "$ll" = 0 ]; then
    cmp -s "$tmp/quiet.verdicts" "$tmp/loaded.verdicts" || fail "values differ with no late TD_FB"
    cmp -s "$tmp/quiet/feedback-dropout/trace.log" "$tmp/loaded/feedback-dropout/trace.log" ||
        fail "traces differ with no late TD_FB"
    same="same values and trace"
else
    same="late TD_FB quiet $lq, loaded $ll: values $(cut -d' ' -f3 "$tmp/quiet.verdicts" | tr '\n' ' ')/ $(cut -d' ' -f3 "$tmp/loaded.verdicts" | tr '\n' ' ')"
fi
echo "PASS feedback-dropout: the same verdicts quiet and under load ($same)"
