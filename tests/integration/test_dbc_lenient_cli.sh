#!/bin/bash
# decode and protocol on DBC files with deviations: every problem reported as
# file:line:col: warning|error:, the file decoded when there are warnings only, refused with
# --strict (exit 2); --signals, --format long, the qualified CSV header, --line-buffered.
set -u
D=${BUILD:-build}/drillhil
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=0
check() { # what, status of the condition
    if [ "$2" -eq 0 ]; then echo "ok: $1"; else echo "FAIL: $1"; failed=$((failed + 1)); fi
}

# warnings only: decoded, the warnings and a summary on stderr
f=tests/data/dbc/ok_missing_semicolon.dbc
echo '(1.000000) vcan0 100#0100000000000000' | "$D" decode --dbc $f --format long > "$work/out" 2> "$work/err"
[ $? -eq 0 ]; check "lenient decode exits 0" $?
[ "$(grep -c "^$f:[0-9]*:[0-9]*: warning: missing ';'" "$work/err")" -eq 3 ]; check "three warnings, one pass" $?
grep -q "loaded with 3 warnings" "$work/err"; check "summary line" $?
printf 't,message,signal,value,unit\n1.000000,M,S,1,\n' | cmp -s - "$work/out"; check "long format row" $?
echo '(1.000000) vcan0 100#0100000000000000' | "$D" decode --dbc $f --strict > "$work/out" 2> "$work/err"
[ $? -eq 2 ] && [ ! -s "$work/out" ]; check "--strict refuses it (exit 2, no output)" $?
[ "$(grep -c ": error: missing ';'" "$work/err")" -eq 3 ]; check "--strict: the warnings as errors" $?
"$D" protocol --dbc $f --strict > /dev/null 2>&1; [ $? -eq 2 ]; check "protocol --strict exits 2" $?
"$D" protocol --dbc $f > "$work/p.md" 2> /dev/null; [ $? -eq 0 ] && grep -q '^## M (0x100)' "$work/p.md"
check "protocol prints it leniently" $?

# a refusal: every error of the file, exit 2
"$D" decode --dbc tests/data/dbc/bad_several_errors.dbc /dev/null 2> "$work/err"
[ $? -eq 2 ]; check "refused file: exit 2" $?
[ "$(grep -c ': error: ' "$work/err")" -eq 3 ] && grep -q '3 errors, 3 warnings: not loaded' "$work/err"
check "refused file: all three errors reported ($(tr '\n' '|' < "$work/err"))" $?

# extended multiplexing in text and CSV; --signals picks columns in its order
cat > "$work/x.log" <<'LOG'
(1.000000) vcan0 18FECA15#0102341200000007
(2.000000) vcan0 18FECA15#12000080000000FF
(3.000000) vcan0 200#00100000
LOG
"$D" decode --dbc tests/data/extmux.dbc "$work/x.log" > "$work/out" 2>&1
grep -q 'EXTMUX Top=1 Sub=2 A=2330.0 V Always=7$' "$work/out" && grep -q 'EXTMUX Top=18 B=-32768 Always=255$' "$work/out"
check "SG_MUL_VAL_ decoded in text" $?
"$D" decode --dbc tests/data/extmux.dbc --csv --signals Always,EXTMUX.B,A "$work/x.log" > "$work/out"
printf 't,message,Always,B,A\n1.000000,EXTMUX,7,,2330.0\n2.000000,EXTMUX,255,-32768,\n' | cmp -s - "$work/out"
check "--signals: columns in the given order, rows of other messages left out" $?
"$D" decode --dbc tests/data/extmux.dbc --signals Nope "$work/x.log" > /dev/null 2> "$work/err"
[ $? -eq 2 ] && grep -q "no signal 'Nope'" "$work/err"; check "--signals with an unknown name: exit 2" $?
"$D" decode --dbc tests/data/extmux.dbc --signals A,EXTMUX.A "$work/x.log" > /dev/null 2> "$work/err"
[ $? -eq 2 ] && grep -q "EXTMUX.A chosen twice" "$work/err"; check "--signals naming a signal twice: exit 2" $?
"$D" decode --dbc tests/data/extmux.dbc --format wide /dev/null > /dev/null 2>&1; [ $? -eq 2 ]
check "--format wide: exit 2" $?

# a signal name in two messages is headed MESSAGE.SIGNAL
sed 's/SG_ Always :/SG_ Flag :/' tests/data/extmux.dbc > "$work/dup.dbc"
"$D" decode --dbc "$work/dup.dbc" --csv /dev/null | grep -q '^t,message,Top,Sub,A,D,B,C,EXTMUX.Flag,Counter,PLAIN.Flag$'
check "CSV header qualifies a shared name" $?

# --line-buffered: each row leaves at once on a pipe that stays open
/usr/bin/python3 - "$D" <<'PY'
import select, subprocess, sys
p = subprocess.Popen([sys.argv[1], "decode", "--dbc", "tests/data/extmux.dbc", "--line-buffered"],
                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
p.stdin.write("(1.000000) vcan0 200#00100000\n")
p.stdin.flush()
ready, _, _ = select.select([p.stdout], [], [], 60)  # generous: only a lost line fails
line = p.stdout.readline() if ready else ""
p.stdin.close()
p.wait()
sys.exit(0 if line.startswith("1.000000 vcan0 PLAIN Counter=1 Flag=0") else 1)
PY
check "--line-buffered: the line arrives while stdin is still open" $?

if [ $failed -ne 0 ]; then exit 1; fi
echo "PASS dbc lenient cli"
