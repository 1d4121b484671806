#!/usr/bin/env bash
# Regressions between controller builds (issue 23, items 6 and 9): `drillhil test --values-out`
# writes every check's value; `--baseline` holds a run against it. On vcan0 in lockstep with
# tag-bottom under its Z-Torque controller:
# - the same build against its own values: nothing moved, exit 0 (lockstep is deterministic);
# - a baseline whose ssi value is 10 % off: MOVED tag-bottom/ssi, exit 1 though every check
#   passes, and JUnit shows it as a failure of type baseline, each check's value and limit as
#   properties, each testcase's time the scenario's wall time;
# - the same with `tolerance = 0.2` on that check: not moved;
# - a bad baseline file: exit 2 before anything runs, the file and position named.
. "$(dirname "$0")/scenario_test.sh"
scn=tests/scenarios/tag-bottom.ini

rc=0; $T --values-out "$tmp/v1.json" "$scn" >"$tmp/1.out" 2>&1 || rc=$?
[ $rc -eq 0 ] || fail "first run: exit $rc: $(cat "$tmp/1.out")"
/usr/bin/python3 - "$tmp/v1.json" "$tmp/1.out" <<'PY' || fail "values file"
import json, sys
v = json.load(open(sys.argv[1]))
assert v["drillhil_values"] == 1
printed = {l.split()[1]: l.split()[2] for l in open(sys.argv[2]) if l.startswith(("PASS", "FAIL"))}
got = {f'{c["scenario"]}/{c["check"]}': c for c in v["checks"]}
assert set(got) == set(printed), (set(got), set(printed))
for k, c in got.items():
    assert abs(float(printed[k].split("=")[1]) - c["value"]) <= 1e-5 * max(1, abs(c["value"])), (k, c)
    assert c["tolerance"] == 0.05 and c["pass"] is True, c
print(f"values: {len(got)} checks, as printed")
PY

rc=0; $T --baseline "$tmp/v1.json" --junit "$tmp/same.xml" "$scn" >"$tmp/2.out" 2>&1 || rc=$?
[ $rc -eq 0 ] && grep -q '^baseline: 4 compared, 0 moved, 0 new$' "$tmp/2.out" ||
    fail "against itself: exit $rc: $(cat "$tmp/2.out")"
echo "same build: 4 compared, 0 moved, exit 0"

/usr/bin/python3 - "$tmp/v1.json" "$tmp/off.json" <<'PY'
import json, sys
v = json.load(open(sys.argv[1]))
for c in v["checks"]:
    if c["check"] == "ssi":
        c["value"] *= 1.1
json.dump(v, open(sys.argv[2], "w"))
PY
rc=0; $T --baseline "$tmp/off.json" --junit "$tmp/off.xml" "$scn" >"$tmp/3.out" 2>&1 || rc=$?
[ $rc -eq 1 ] || fail "moved baseline: exit $rc (want 1): $(cat "$tmp/3.out")"
grep -q '^MOVED tag-bottom/ssi value=' "$tmp/3.out" && grep -q '^baseline: 4 compared, 1 moved, 0 new$' "$tmp/3.out" ||
    fail "moved baseline lines: $(cat "$tmp/3.out")"
grep -q '^FAIL' "$tmp/3.out" && fail "a check failed: the exit must come from the baseline alone"
/usr/bin/python3 - "$tmp/off.xml" <<'PY' || fail "JUnit of the moved run"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
s = root.find("testsuite")
wall = float(s.get("time"))
moved = []
for c in s.findall("testcase"):
    assert float(c.get("time")) == wall, (c.attrib, wall)
    props = {p.get("name"): p.get("value") for p in c.find("properties").findall("property")}
    assert {"value", "limit", "baseline", "moved"} <= set(props), props
    f = c.find("failure")
    if f is not None:
        assert f.get("type") == "baseline" and "moved from baseline=" in f.get("message"), f.attrib
        moved.append(c.get("name"))
    assert (props["moved"] == "1") == (f is not None), props
assert moved == ["ssi"] and s.get("failures") == "1", (moved, s.attrib)
print("junit: ssi a failure of type baseline; value, limit, baseline as properties; time = the scenario's")
PY
echo "10 % off: MOVED tag-bottom/ssi, exit 1"

awk '{print} /^\[check.ssi\]$/ {print "tolerance = 0.2"}' "$scn" >"$tmp/tol.ini"
grep -q '^tolerance = 0.2$' "$tmp/tol.ini" || fail "no [check.ssi] in $scn"
rc=0; $T --baseline "$tmp/off.json" "$tmp/tol.ini" >"$tmp/4.out" 2>&1 || rc=$?
[ $rc -eq 0 ] && grep -q '^baseline: 4 compared, 0 moved, 0 new$' "$tmp/4.out" ||
    fail "tolerance 0.2: exit $rc: $(cat "$tmp/4.out")"
echo "tolerance = 0.2: not moved"

printf '{"drillhil_values": 1,\n "checks": [' >"$tmp/bad.json"
rc=0; $T --controller /nonexistent --baseline "$tmp/bad.json" "$scn" >"$tmp/5.out" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "baseline $tmp/bad.json:2:" "$tmp/5.out" || fail "bad baseline: exit $rc: $(cat "$tmp/5.out")"
echo "PASS drillhil test --values-out / --baseline"
