#!/usr/bin/env bash
# Issue 28 item 9, outputs: every writer checks every write and the close (gnuplot's exit status
# and the picture it wrote included): on a full file system (a 16 kB tmpfs, root in the guest;
# /dev/full for a stream) `drillhil eds`, `plot --out`, `batch --csv` and `test --junit` exit 1
# and leave no partial or stale file. No output path follows a symbolic link or leaves its
# directory: links planted at sweep's DIR/map.gp and DIR/map.png, at test's DIR/NAME and at
# --out itself are refused with their targets untouched, a scenario `name = ../../x` is refused
# before anything runs. A trace-driven batch in which no command is accepted is an error (exit
# 1, its old CSV removed). The JUnit file is replaced whole before the first scenario and after
# each: a `drillhil test` killed by SIGKILL leaves a well-formed file of this run (the finished
# scenario's verdicts, the rest "not run"), not the previous run's.
fail() { echo "FAIL: $*"; exit 1; }
. "$(dirname "$0")/bus_test.sh"
D=$BUILD/drillhil
DBC=dbc/drillstring.dbc
must() {   # STATUS NEEDLE CMD...: that exit status and NEEDLE in its output
    local want=$1 needle=$2 rc=0
    shift 2
    "$@" >"$tmp/out" 2>&1 </dev/null || rc=$?
    { [ $rc -eq "$want" ] && grep -qF -- "$needle" "$tmp/out"; } || fail "exit $rc (want $want, '$needle'): $*: $(cat "$tmp/out")"
    echo "ok: exit $rc: $(grep -F -- "$needle" "$tmp/out" | head -1)"
}
no_temp() { ! ls -a "$1" | grep -q '^\.drillhil-' || fail "a temporary was left in $1: $(ls -a "$1")"; }
fw="$BUILD/drive-fw --iface {iface} --dbc {dbc} --law pi --speed-rpm {rpm} --setpoint bus --lockstep"
fw="$fw --string well-b --pipe-od 0.146529 --pipe-id 0.123024 --pipe-length 500 --bha-inertia 317.6"
fw="$fw --start-timeout-ms 30000"
scenario() {   # NAME DURATION: a short lockstep scenario
    printf '[scenario]\nname = %s\nduration = %s\nsetpoint_rpm = 90\n[plant]\npipe_length = 500\n' "$1" "$2"
    printf '[bit]\nwob = 60000\n[check.no_fault]\nfaults = none\n'
}
T=("$D" test --iface "$IFACE" --dbc "$DBC" --controller "$fw")
trace_of() { for i in $(seq 0 2000); do printf '(%d.%06d) vcan0 101#%02x00000000000000\n' $((i / 100)) $((i % 100 * 10000)) $((i % 256)); done; }
trace_of >"$tmp/t.log"

# --- a full disk -------------------------------------------------------------------------------
"$D" eds --node-id 5 >/dev/full 2>"$tmp/err" && fail "eds to /dev/full exited 0"
grep -q "No space left on device" "$tmp/err" || fail "eds to /dev/full: $(cat "$tmp/err")"
echo "ok: eds to /dev/full: $(cat "$tmp/err")"
mkdir "$tmp/full"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=16k tmpfs "$tmp/full" 2>/dev/null; then
    "$D" eds --node-id 5 >"$tmp/full/x.eds" 2>"$tmp/err" && fail "eds to a full tmpfs exited 0 ($(wc -c <"$tmp/full/x.eds") bytes)"
    echo "ok: eds to a full tmpfs: $(cat "$tmp/err")"
    rm -f "$tmp/full/x.eds"
    must 1 "No space left on device" "$D" plot --dbc "$DBC" --signals TD_CMD.TD_TorqueCmd --size 4000x3000 \
        --out "$tmp/full/big.png" "$tmp/t.log"
    [ ! -e "$tmp/full/big.png" ] || fail "plot left a truncated big.png ($(wc -c <"$tmp/full/big.png") bytes)"
    echo "old" >"$tmp/full/b.csv"
    must 1 "No space left on device" "$D" batch --preset seed-lab --duration 20 --csv "$tmp/full/b.csv"
    [ ! -e "$tmp/full/b.csv" ] || fail "batch left a CSV on the full disk"
    echo "<old/>" >"$tmp/full/j.xml"
    dd if=/dev/zero of="$tmp/full/fill" bs=1k count=64 2>/dev/null   # fails when full: the point
    scenario short 0.2 >"$tmp/short.ini"
    must 1 "No space left on device" "${T[@]}" --junit "$tmp/full/j.xml" "$tmp/short.ini"
    [ ! -e "$tmp/full/j.xml" ] || fail "test left a stale or partial JUnit on the full disk: $(cat "$tmp/full/j.xml")"
    no_temp "$tmp/full"
    umount "$tmp/full"
else
    echo "skip: the full tmpfs (needs root and tmpfs: the guest has both)"
fi

# --- symbolic links and names that leave their directory ---------------------------------------
echo "precious" >"$tmp/target"
mkdir "$tmp/sw"
ln -s "$tmp/target" "$tmp/sw/map.gp"
ln -s "$tmp/target" "$tmp/sw/map.png"
must 1 "map.gp: is a symbolic link" "$D" sweep --preset field-2dof --rpm 60:100:40 --wob 50:150:100 --law pi \
    --duration 1 --set sim.ssi_window=0.5 --jobs 2 --out "$tmp/sw"
rm "$tmp/sw/map.gp"
must 1 "map.png: is a symbolic link" "$D" sweep --merge "$tmp/sw"
[ -L "$tmp/sw/map.png" ] && [ "$(cat "$tmp/target")" = "precious" ] || fail "a sweep wrote through a link"
ln -s "$tmp/sw" "$tmp/swlink"
must 2 "is a symbolic link" "$D" sweep --preset field-2dof --rpm 60:100:40 --wob 50:150:100 --law pi \
    --duration 1 --set sim.ssi_window=0.5 --jobs 2 --out "$tmp/swlink"

scenario victim 0.2 >"$tmp/victim.ini"
mkdir -p "$tmp/tout" "$tmp/elsewhere"
ln -s "$tmp/elsewhere" "$tmp/tout/victim"
# from an empty working directory: the refused DIR/NAME's files must not land there either
# (trace.csv, events.csv and plot.gp did, by their bare names)
mkdir "$tmp/cwd"
abs_build=$(cd "$BUILD" && pwd)
T_ABS=("$abs_build/drillhil" test --iface "$IFACE" --dbc "$PWD/$DBC" --controller "${fw//$BUILD\//$abs_build/}")
(cd "$tmp/cwd" && must 1 "is a symbolic link" "${T_ABS[@]}" --out "$tmp/tout" "$tmp/victim.ini") || exit 1
grep -q "^ERROR victim" "$tmp/out" || fail "no ERROR line for the linked DIR/NAME: $(cat "$tmp/out")"
[ -z "$(ls -A "$tmp/elsewhere")" ] || fail "test wrote through the linked DIR/NAME: $(ls -A "$tmp/elsewhere")"
[ -z "$(ls -A "$tmp/cwd")" ] || fail "a refused DIR/NAME's files were written to the working directory: $(ls -A "$tmp/cwd")"
ln -s "$tmp/elsewhere" "$tmp/toutlink"
must 1 "is a symbolic link" "${T[@]}" --out "$tmp/toutlink" "$tmp/victim.ini"
[ -z "$(ls -A "$tmp/elsewhere")" ] || fail "test wrote through a linked --out: $(ls -A "$tmp/elsewhere")"
ln -s "$tmp/target" "$tmp/j-link.xml"
must 1 "is a symbolic link" "${T[@]}" --junit "$tmp/j-link.xml" "$tmp/victim.ini"
grep -q "^PASS\|^FAIL\|^ERROR" "$tmp/out" && fail "test ran with a linked --junit: $(cat "$tmp/out")"
[ "$(cat "$tmp/target")" = "precious" ] || fail "a link's target was written"

mkdir -p "$tmp/deep/a/b"
scenario ../../x 0.2 >"$tmp/deep/climb.ini"
must 2 "name = '../../x': not a file name" "${T[@]}" --out "$tmp/deep/a/b" "$tmp/deep/climb.ini"
[ ! -e "$tmp/deep/x" ] && [ ! -e "$tmp/deep/a/x" ] || fail "a scenario name wrote outside --out"

# --- an empty run ------------------------------------------------------------------------------
printf '(0.000000) vcan0 123#0000000000000000\n(0.010000) vcan0 123#0000000000000000\n' >"$tmp/none.log"
echo "old,csv" >"$tmp/old.csv"
must 1 "no step was run (an empty run is an error)" "$D" batch --preset field-2dof --dbc "$DBC" \
    --set drive.source=trace --set drive.trace="$tmp/none.log" --csv "$tmp/old.csv"
grep -q "inf" "$tmp/out" && fail "an empty run printed a summary: $(cat "$tmp/out")"
[ ! -e "$tmp/old.csv" ] || fail "the old CSV of an empty run was left: $(cat "$tmp/old.csv")"
no_temp "$tmp"

# --- the JUnit file after a SIGKILL ------------------------------------------------------------
scenario first 0.5 >"$tmp/first.ini"
scenario second 30 >"$tmp/second.ini"
echo "<old/>" >"$tmp/j.xml"
"${T[@]}" --junit "$tmp/j.xml" "$tmp/first.ini" "$tmp/second.ini" >"$tmp/kill.out" 2>&1 &
pid=$!
pids+=("$pid")
for _ in $(seq 1 600); do   # until the first scenario's verdict is in the file (at most 60 s)
    grep -q 'name="no_fault" classname="first"' "$tmp/j.xml" && break
    sleep 0.1
done
children=$(ps -o pid= --ppid "$pid")
{ kill -KILL "$pid" && wait "$pid"; } 2>/dev/null
for c in $children; do kill -KILL "$c" 2>/dev/null; done
/usr/bin/python3 - "$tmp/j.xml" <<'PY' || fail "the JUnit file after a SIGKILL: $(cat "$tmp/j.xml")"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "testsuites", root.tag
suites = {s.get("name"): s for s in root.iter("testsuite")}
assert set(suites) == {"first", "second"}, suites
assert suites["first"].find("testcase").get("name") == "no_fault", "the first scenario's verdict"
err = suites["second"].find("testcase/error")
assert err is not None and "not run" in err.get("message"), "the second scenario as not run"
PY
echo "ok: after a SIGKILL the JUnit file is this run's: first's verdict, second not run"
echo "PASS writes checked on a full disk, no link followed, no name leaves --out, empty run refused, JUnit atomic"
