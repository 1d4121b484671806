#!/usr/bin/env bash
# `drillhil test` on vcan0 (issue 10, "Done when"): the stock scenarios of tests/scenarios against
# drive-fw with each of pi, softtorque and ztorque give the verdict table of docs/testing.md
# (the stiff PI fails the stick-slip criteria the other two pass); the JUnit file parses as XML
# with the elements and attributes Jenkins/GitLab read; a scenario run twice in lockstep gives
# byte-identical traces and the same values; --out writes trace.log, trace.csv, plot.png and
# report.md; a controller that cannot start or dies is an ERROR (exit 1); a bad scenario exits 2
# before anything runs.
. "$(dirname "$0")/scenario_test.sh"

fw() {   # the stock scenarios' controller with law $1 (and extra options)
    local law=$1; shift
    echo "{drive_fw} --iface {iface} --dbc {dbc} --law $law --speed-rpm {rpm} --setpoint bus --lockstep {string}" \
        "--zt-source torque-sub --kz 0.25 --speed-ramp 47.75 --auto-reset 20 --start-timeout-ms 30000 $*"
}

# The verdict table of docs/testing.md, "Verdicts of the shipped laws": law scenario/check verdict.
# The dropout waits 150 ms in a silence (lockstep: drive-fw waits that long in wall time for each
# of the 50 silent periods but the first; the feedback timeout is counted in periods,
# test_drive_fw_dropout.sh).
expected=tests/scenarios/verdicts.txt
[ -s "$expected" ] || fail "no $expected"
scen=(tests/scenarios/formation-change.ini tests/scenarios/low-rpm-high-wob.ini
      tests/scenarios/setpoint-step.ini tests/scenarios/tag-bottom.ini tests/scenarios/wob-step.ini)
for law in pi softtorque ztorque; do
    $T --junit "$tmp/$law.xml" --controller "$(fw $law)" "${scen[@]}" >"$tmp/$law.out" 2>"$tmp/$law.err"
    rc=$?
    if [ $law = ztorque ]; then   # its setpoint step again with --out: the first of the two determinism runs
        $T --out "$tmp/out1" --controller "$(fw $law)" tests/scenarios/setpoint-step.ini >"$tmp/det1.out" 2>&1 ||
            [ $? -eq 1 ] || fail "determinism run 1: $(cat "$tmp/det1.out")"
    fi
    $T --junit "$tmp/$law-dropout.xml" --controller "$(fw $law --fb-silence-wait-ms 150)" \
        tests/scenarios/feedback-dropout.ini >>"$tmp/$law.out" 2>>"$tmp/$law.err"
    rc2=$?
    grep -q '^scenarios: [0-9]* passed, [0-9]* failed, 0 xfailed, 0 xpassed$' "$tmp/$law.out" || fail "$law: no summary line: $(cat "$tmp/$law.out" "$tmp/$law.err")"
    grep -q '^ERROR' "$tmp/$law.out" && fail "$law: $(grep '^ERROR' "$tmp/$law.out")"
    for r in $rc $rc2; do [ "$r" -eq 0 ] || [ "$r" -eq 1 ] || fail "$law: exit $r: $(cat "$tmp/$law.err")"; done
    if grep -q '^FAIL' "$tmp/$law.out"; then want=1; else want=0; fi
    [ $(( rc > rc2 ? rc : rc2 )) -eq $want ] || fail "$law: exit $rc/$rc2 does not match the verdicts"
    awk -v law=$law '/^(PASS|FAIL) / { print law, $2, $1 }' "$tmp/$law.out"
done | sort >"$tmp/got.txt"
grep -v '^#' "$expected" | sort | diff -u - "$tmp/got.txt" || fail "verdicts differ from $expected (docs/testing.md)"
echo "verdict table: $(wc -l <"$tmp/got.txt") verdicts of 6 scenarios x 3 laws as in docs/testing.md"
# the stick-slip criteria that tell the stiff PI from the other two (issue 10, Done when)
n=0
for s in low-rpm-high-wob formation-change tag-bottom; do
    for c in stuck bit_min ssi; do
        grep -q "^pi $s/$c FAIL" "$tmp/got.txt" || fail "pi passes $s/$c"
        grep -q "^softtorque $s/$c PASS" "$tmp/got.txt" && grep -q "^ztorque $s/$c PASS" "$tmp/got.txt" ||
            fail "softtorque or ztorque fails $s/$c"
        n=$((n + 1))
    done
done
echo "stick-slip: the stiff PI fails the $n stick-slip criteria of 3 scenarios that softtorque and ztorque pass"

# JUnit: the elements and attributes CI systems read
/usr/bin/python3 - "$tmp/pi.xml" "$tmp/pi.out" <<'PY' || fail "JUnit file"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "testsuites", root.tag
suites = root.findall("testsuite")
assert len(suites) == 5, len(suites)
lines = [l.split() for l in open(sys.argv[2]) if l.startswith(("PASS", "FAIL"))]
failed = {l[1] for l in lines if l[0] == "FAIL"}
n = 0
for s in suites:
    for a in ("name", "tests", "failures", "errors", "time"):
        assert a in s.attrib, (s.attrib, a)
    float(s.get("time"))
    cases = s.findall("testcase")
    assert int(s.get("tests")) == len(cases)
    assert int(s.get("failures")) == sum(1 for c in cases if c.find("failure") is not None)
    for c in cases:
        n += 1
        assert c.get("classname") == s.get("name") and c.get("name") and float(c.get("time")) >= 0
        f = c.find("failure")
        assert (f is not None) == (s.get("name") + "/" + c.get("name") in failed), c.attrib
        if f is not None:
            assert f.get("message").startswith("value=") and " limit=" in f.get("message")
assert n == sum(1 for l in lines if "feedback-dropout" not in l[1])
print(f"junit: {len(suites)} testsuites, {n} testcases, {len(failed)} failures as printed")
PY

# determinism, --out and report.md: one scenario twice
$T --out "$tmp/out2" --controller "$(fw ztorque)" tests/scenarios/setpoint-step.ini >"$tmp/det2.out" 2>&1 ||
    [ $? -eq 1 ] || fail "determinism run 2: $(cat "$tmp/det2.out")"
for f in trace.log trace.csv plot.png controller.log; do
    [ -s "$tmp/out1/setpoint-step/$f" ] || fail "--out: no setpoint-step/$f"
done
cmp -s "$tmp/out1/setpoint-step/trace.log" "$tmp/out2/setpoint-step/trace.log" || fail "lockstep traces differ"
cmp -s "$tmp/det1.out" "$tmp/det2.out" || fail "check values differ: $(diff "$tmp/det1.out" "$tmp/det2.out")"
grep -q '^103#' <(awk '{print $3}' "$tmp/out1/setpoint-step/trace.log") || fail "no TD_SETPOINT in the trace"
grep -q 'setpoint-step | settle' "$tmp/out1/report.md" || fail "report.md has no verdict table"
grep -q '(setpoint-step/plot.png)' "$tmp/out1/report.md" || fail "report.md does not link the plot"
file "$tmp/out1/setpoint-step/plot.png" | grep -q PNG || fail "plot.png is not a PNG"
echo "determinism: two lockstep runs, byte-identical traces ($(wc -l <"$tmp/out1/setpoint-step/trace.log") frames), same values"

# a controller that cannot start, one that dies: ERROR, exit 1, <error> in JUnit
rc=0; $T --junit "$tmp/err.xml" --controller "/nonexistent/ctl" tests/scenarios/tag-bottom.ini >"$tmp/e.out" 2>&1 || rc=$?
[ $rc -eq 1 ] && grep -q '^ERROR tag-bottom: cannot start' "$tmp/e.out" || fail "missing controller: exit $rc: $(cat "$tmp/e.out")"
grep -q '<error message=' "$tmp/err.xml" || fail "no <error> for a controller that cannot start"
rc=0; $T --controller "$(fw pi --duration 1)" tests/scenarios/tag-bottom.ini >"$tmp/e.out" 2>&1 || rc=$?
[ $rc -eq 1 ] && grep -q '^ERROR tag-bottom: controller died' "$tmp/e.out" || fail "dying controller: exit $rc: $(cat "$tmp/e.out")"
echo "errors: a controller that cannot start or dies is an ERROR, exit 1"

# a bad scenario is refused before anything runs: FILE:LINE, exit 2
printf '[scenario]\nduration = 2\n[check.x]\nsignal = bit_rpm\nwindow = 1:3\nmax = 5\n' >"$tmp/bad.ini"
rc=0; $T --controller /nonexistent "$tmp/bad.ini" >"$tmp/b.out" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "bad.ini:3: \[check.x\]: window 1:3 ends after the run" "$tmp/b.out" ||
    fail "bad scenario: exit $rc: $(cat "$tmp/b.out")"
echo "PASS drillhil test: verdicts, JUnit, determinism, --out, errors and refusals"
