#!/usr/bin/env bash
# `--iface lo` (an interface that exists but is no CAN device; issue 12, finding 6): every
# command that opens the bus says "lo is not a CAN interface" (can_socket_open_why, one text)
# instead of the kernel's "No such device"; drillhil test says it before any controller starts,
# exit 2, and writes no plot, trace or report.
fail() { echo "FAIL: $*"; exit 1; }
. "$(dirname "$0")/bus_test.sh"
want="--iface lo: lo is not a CAN interface (vcan0, can0: ip -details link)"
expect() {   # name, exit status, command...
    local name=$1 st=$2; shift 2
    local rc=0
    "$@" >"$tmp/out" 2>"$tmp/err" || rc=$?
    [ $rc -eq "$st" ] || fail "$name: exit $rc, expected $st: $(cat "$tmp/err")"
    grep -qF -- "$want" "$tmp/err" || fail "$name: no '$want' in: $(cat "$tmp/err")"
}
expect "drillhil run" 2 "$BUILD/drillhil" run --iface lo --duration 1
expect "drillhil test" 2 "$BUILD/drillhil" test --iface lo --out "$tmp/o" tests/scenarios/setpoint-step.ini
[ ! -e "$tmp/o" ] || fail "drillhil test wrote $(ls -R "$tmp/o")"
grep -q "controller\|gnuplot" "$tmp/err" && fail "drillhil test went on: $(cat "$tmp/err")"
expect "drillhil monitor" 1 "$BUILD/drillhil" monitor --iface lo --dbc dbc/drillstring.dbc --duration 1
expect "drive-fw" 1 "$BUILD/drive-fw" --iface lo --law pi --speed-rpm 60 --lockstep --start-timeout-ms 100
expect "drive-fw cia402" 1 "$BUILD/drive-fw" --iface lo --protocol cia402 --law pi --speed-rpm 60 --lockstep \
    --start-timeout-ms 100
echo "PASS --iface lo: drillhil run, test, monitor and drive-fw (dbc, cia402) say it is not a CAN interface"
