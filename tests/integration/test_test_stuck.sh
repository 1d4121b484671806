#!/usr/bin/env bash
# The stuck criterion and the SSI's "not available" (issue 23, items 3 and 4), on vcan0 in lockstep:
# Well B off bottom under the stiff PI (the stock wellb-offbottom) sticks for seconds at a time.
# - stuck_time_max is the longest continuous interval of |bit speed| < sim.stuck_speed (0.1 rad/s):
#   6.19 s, the value the recorded bit speed gives (the bit law's stick flag, flickering inside a
#   stick phase, gave 0.89 s and a stuck share of 4.4 % for 47 %); the trace's stuck column and
#   the bus's BIT_Stuck say the same as the speed;
# - a larger sim.stuck_speed in the scenario's [sim] gives a longer interval;
# - the SSI (20 s window) is not available during the first 20 s: an ssi_max check over them
#   reports n/a and fails, the JUnit property value is "n/a", the values file holds null and the
#   trace.csv's ssi column is empty there.
. "$(dirname "$0")/scenario_test.sh"

# the stock scenario without its expect = fail, with a stuck check and an SSI check before the window is full
scn() {   # $1: extra [sim] lines
    sed '/^expect = fail/,/^    stick-slip (the bit peaks/d' tests/scenarios/wellb-offbottom.ini
    printf '\n[sim]\n%s\n\n[check.stuck]\nwindow = 0:20\nstuck_time_max = 0.1\n' "$1"
    printf '\n[check.ssi_early]\nwindow = 0:15\nssi_max = 1\n'
}
scn "" >"$tmp/wb.ini"
scn "stuck_speed = 2" >"$tmp/wb2.ini"
grep -q '^expect' "$tmp/wb.ini" && fail "the scenario still expects a failure"

rc=0; $T --out "$tmp/out" --junit "$tmp/wb.xml" --values-out "$tmp/wb.json" "$tmp/wb.ini" >"$tmp/wb.out" 2>&1 || rc=$?
[ $rc -eq 1 ] || fail "exit $rc (want 1: the checks fail): $(cat "$tmp/wb.out")"
rc=0; $T --out "$tmp/out2" "$tmp/wb2.ini" >"$tmp/wb2.out" 2>&1 || rc=$?
[ $rc -eq 1 ] || fail "stuck_speed = 2: exit $rc: $(cat "$tmp/wb2.out")"
grep -q '^FAIL wellb-offbottom/ssi_early value=n/a limit=1$' "$tmp/wb.out" ||
    fail "the SSI before its window is full is not n/a: $(grep ssi_early "$tmp/wb.out")"
"$BUILD/drillhil" decode --dbc dbc/drillstring.dbc "$tmp/out/wellb-offbottom/trace.log" |
    grep ' BIT_STATE ' >"$tmp/bit.txt" || fail "no BIT_STATE in the trace"

/usr/bin/python3 - "$tmp" <<'PY' || fail "stuck time, trace and bus disagree"
import csv, json, math, re, sys, xml.etree.ElementTree as ET
tmp = sys.argv[1]
def value(out, check):
    m = re.search(rf"^FAIL wellb-offbottom/{check} value=(\S+) ", open(out).read(), re.M)
    assert m, (out, check)
    return float(m.group(1))
def longest(rows, below):
    best = run = 0
    for r in rows:
        run = run + 1 if below(r) else 0
        best = max(best, run)
    return round(best * 0.01, 9)   # one sample per 10 ms period
rows = list(csv.DictReader(open(f"{tmp}/out/wellb-offbottom/trace.csv")))
rpm = 30.0 / math.pi                      # rad/s -> rpm
stuck_speed = 0.1 * rpm                   # sim.stuck_speed's default, in rpm
got = value(f"{tmp}/wb.out", "stuck")
want = longest(rows, lambda r: abs(float(r["bit_rpm"])) < stuck_speed)
assert abs(got - want) < 1e-9 and got >= 5.0, (got, want)
flag = sum(1 for r in rows if r["stuck"] == "1")
below = sum(1 for r in rows if abs(float(r["bit_rpm"])) < stuck_speed)
assert flag == below and flag > 0.4 * len(rows), (flag, below, len(rows))
# the bus: BIT_Stuck against BIT_Speed (0.05 rpm steps: a speed within one step of the threshold is not judged)
n = 0
for line in open(f"{tmp}/bit.txt"):
    speed = float(re.search(r"BIT_Speed=(\S+) rpm", line).group(1))
    stuck = re.search(r"BIT_Stuck=(\w+)", line).group(1)
    if abs(abs(speed) - stuck_speed) > 0.05:
        assert (stuck == "STUCK") == (abs(speed) < stuck_speed), line
        n += 1
assert n > 1000, n
got2 = value(f"{tmp}/wb2.out", "stuck")
rows2 = list(csv.DictReader(open(f"{tmp}/out2/wellb-offbottom/trace.csv")))
want2 = longest(rows2, lambda r: abs(float(r["bit_rpm"])) < 2.0 * rpm)
assert abs(got2 - want2) < 1e-9 and got2 > got, (got2, want2, got)
# the SSI: not available before the 20 s window is full
early = [r["ssi"] for r in rows if float(r["t_s"]) < 19.995]
assert early and all(s == "" for s in early), set(early)
props = {}
for c in ET.parse(f"{tmp}/wb.xml").getroot().iter("testcase"):
    props[c.get("name")] = {p.get("name"): p.get("value") for p in c.iter("property")}
assert props["ssi_early"]["value"] == "n/a", props
values = {e["check"]: e for e in json.load(open(f"{tmp}/wb.json"))["checks"]}
assert values["ssi_early"]["value"] is None and values["stuck"]["value"] == got, values
print(f"stuck_time_max {got} s = the longest |bit speed| < 0.1 rad/s of the trace ({100 * flag / len(rows):.0f} % "
      f"of the periods), BIT_Stuck agrees on {n} frames; stuck_speed = 2 rad/s: {got2} s; SSI n/a for 20 s")
PY
echo "PASS stuck criterion and SSI n/a"
