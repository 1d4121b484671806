#!/usr/bin/env bash
# Condition-triggered events (issue 23, item 7) on vcan0 in lockstep against drive-fw:
# - the stock tag-on-speed (when = BIT_STATE.BIT_Speed > 60rpm for 0.5s: a DBC signal as
#   decoded from the bus) run twice fires at the same simulated time, with byte-identical
#   traces; the WOB ramp starts at the firing and not before; the firing time is on stdout, in
#   events.csv, the JUnit properties and the --values-out JSON, and the checks with after = tag
#   measure from it;
# - a condition that never fires: EVENT ... never, the check after it FAILs ("event X never
#   fired", JUnit failure type never_fired, exit 1) unless it says never_fired = skip (SKIP,
#   JUnit skipped); a plant output (top_rpm) as the signal fires;
# - malformed when lines are refused with FILE:LINE before anything runs (exit 2).
fail() { echo "FAIL: $*"; exit 1; }
. "$(dirname "$0")/bus_test.sh"
T="$BUILD/drillhil test"

for k in 1 2; do
    rc=0
    $T --out "$tmp/out$k" --junit "$tmp/j$k.xml" --values-out "$tmp/v$k.json" tests/scenarios/tag-on-speed.ini \
        >"$tmp/r$k.out" 2>&1 || rc=$?
    [ $rc -eq 0 ] || fail "tag-on-speed run $k: exit $rc: $(cat "$tmp/r$k.out")"
done
ev=$(grep -E '^EVENT tag-on-speed/tag fired at [0-9.]+$' "$tmp/r1.out") || fail "no EVENT line: $(cat "$tmp/r1.out")"
grep -qxF "$ev" "$tmp/r2.out" || fail "the second run fired elsewhere: $ev / $(grep '^EVENT' "$tmp/r2.out")"
cmp -s "$tmp/out1/tag-on-speed/trace.log" "$tmp/out2/tag-on-speed/trace.log" || fail "traces differ"
cmp -s "$tmp/out1/tag-on-speed/events.csv" "$tmp/out2/tag-on-speed/events.csv" || fail "events.csv differ"
/usr/bin/python3 - "$tmp" "${ev##* }" <<'PY' || fail "tag-on-speed records"
import csv, json, sys, xml.etree.ElementTree as ET
d, t = sys.argv[1], float(sys.argv[2])
rows = list(csv.DictReader(open(f"{d}/out1/tag-on-speed/events.csv")))
assert rows == [{"event": "tag", "trigger": "when", "n": "1", "t_s": f"{t:.3f}"}], rows
trace = [{k: float(v) if v != "" else float("nan") for k, v in r.items()} for r in csv.DictReader(open(f"{d}/out1/tag-on-speed/trace.csv"))]
dt = trace[1]["t_s"] - trace[0]["t_s"]
# a ramp from the firing at t: the period from t still has the old WOB (as a ramp from `at` does)
before = [r for r in trace if r["t_s"] <= t + dt + 1e-9]
after = [r for r in trace if r["t_s"] > t + dt + 1e-9]
assert all(r["wob_n"] == 0.0 for r in before), "the WOB moved before the firing"
assert after[0]["wob_n"] > 0.0, ("the ramp does not start at the firing", after[0])
held = [r for r in trace if t - 0.4 <= r["t_s"] <= t]
assert held and all(r["bit_rpm"] > 59.0 for r in held), ("fired without the bit above 60 rpm for 0.5 s", held)
suite = ET.parse(f"{d}/j1.xml").getroot().find("testsuite")
props = {p.get("name"): p.get("value") for p in suite.find("properties")}
assert float(props["event.tag"]) == t, props
for c in suite.findall("testcase"):
    cp = {p.get("name"): p.get("value") for p in c.find("properties")}
    if c.get("name") in ("stuck", "bit_min"):
        assert abs(float(cp["from"]) - (t + 2.5)) < 1e-6, (c.get("name"), cp)
v = json.load(open(f"{d}/v1.json"))
e = v["events"]
assert len(e) == 1 and e[0]["event"] == "tag" and e[0]["count"] == 1 and abs(e[0]["fired"][0] - t) < 1e-9, e
assert v == json.load(open(f"{d}/v2.json")), "the values differ between the two runs"
print(f"tag-on-speed: tag fired at {t} s in both runs (the bit above 60 rpm from {held[0]['t_s']} s), "
      f"the WOB ramp from {after[0]['t_s']} s ({after[0]['wob_n']:.0f} N), checks from {t + 2.5} s")
PY

fw="{drive_fw} --iface {iface} --dbc {dbc} --law ztorque --speed-rpm {rpm} --setpoint bus --lockstep {string}"
fw="$fw --zt-source torque-sub --kz 0.25 --speed-ramp 47.75 --start-timeout-ms 30000"
cat >"$tmp/when-never.ini" <<'INI'
[scenario]
duration = 2
setpoint_rpm = 60
[plant]
pipe_length = 500
[event.spun]
when = top_rpm >= 30 for 0.2s
setpoint_rpm = 40
[event.never]
when = BIT_STATE.BIT_Speed > 1000rpm
silence = 0.1
[check.top_after]
signal = top_rpm
after = spun
window = 0:0.3
min = 20
[check.unfired]
signal = bit_rpm
after = never
max = 1000
[check.skipped]
signal = bit_rpm
after = never
never_fired = skip
max = 1000
[check.no_fault]
faults = none
INI
rc=0; $T --junit "$tmp/never.xml" --values-out "$tmp/never.json" --controller "$fw" "$tmp/when-never.ini" \
    >"$tmp/never.out" 2>&1 || rc=$?
[ $rc -eq 1 ] || fail "never: exit $rc (want 1): $(cat "$tmp/never.out")"
for l in 'EVENT when-never/never never' 'FAIL when-never/unfired: event never never fired' \
         'SKIP when-never/skipped: event never never fired' 'PASS when-never/no_fault value=0 limit=0'; do
    grep -qxF "$l" "$tmp/never.out" || fail "no line '$l': $(cat "$tmp/never.out")"
done
grep -qE '^EVENT when-never/spun fired at [0-9.]+$' "$tmp/never.out" || fail "spun: $(cat "$tmp/never.out")"
grep -qE '^PASS when-never/top_after ' "$tmp/never.out" || fail "top_after: $(cat "$tmp/never.out")"
/usr/bin/python3 - "$tmp" <<'PY' || fail "never: JUnit or values"
import json, sys, xml.etree.ElementTree as ET
d = sys.argv[1]
suite = ET.parse(f"{d}/never.xml").getroot().find("testsuite")
assert suite.get("failures") == "1" and suite.get("skipped") == "1", suite.attrib
cases = {c.get("name"): c for c in suite.findall("testcase")}
f = cases["unfired"].find("failure")
assert f is not None and f.get("type") == "never_fired" and f.get("message") == "event never never fired", f
assert cases["skipped"].find("skipped").get("message") == "event never never fired"
props = {p.get("name"): p.get("value") for p in suite.find("properties")}
assert props["event.never"] == "never", props
ev = {e["event"]: e for e in json.load(open(f"{d}/never.json"))["events"]}
assert ev["never"]["count"] == 0 and ev["never"]["fired"] == [], ev
assert ev["spun"]["count"] == 1 and 0.2 <= ev["spun"]["fired"][0] < 2.0, ev
print(f"when-never: never fired (check failed, the skip one skipped); spun fired at {ev['spun']['fired'][0]} s")
PY

head='[scenario]\nduration = 2\n[check.c]\nfaults = none\n'
refuse() {   # name, event or check lines, the message expected after FILE:LINE:
    printf "$head%b" "$2" >"$tmp/$1.ini"
    rc=0; $T --controller /nonexistent "$tmp/$1.ini" >"$tmp/$1.out" 2>&1 || rc=$?
    [ $rc -eq 2 ] && grep -qF "$tmp/$1.ini:$3" "$tmp/$1.out" || fail "$1: exit $rc: $(cat "$tmp/$1.out")"
}
refuse unit '[event.e]\nwhen = BIT_STATE.BIT_Speed < 1furlong for 2s\nsilence = 0.1\n' \
    "6: [event.e]: when = BIT_STATE.BIT_Speed < 1furlong for 2s: BIT_STATE.BIT_Speed: unit 'furlong' unknown"
refuse signal '[event.e]\nwhen = BIT_STATE.BIT_Sped < 1rpm\nsilence = 0.1\n' \
    "6: [event.e]: when = BIT_STATE.BIT_Sped < 1rpm: BIT_STATE.BIT_Sped: message BIT_STATE has no signal"
refuse column '[event.e]\nwhen = bit_speed < 1rpm\nsilence = 0.1\n' "6: [event.e]: when = bit_speed < 1rpm: unknown signal"
refuse both '[event.e]\nat = 1\nwhen = bit_rpm < 1\nsilence = 0.1\n' "5: [event.e]: at and when both given"
refuse neither '[event.e]\nsilence = 0.1\n' "5: [event.e]: needs at = S or when = CONDITION"
refuse syntax '[event.e]\nwhen = bit_rpm <\nsilence = 0.1\n' "6: [event.e]: when = bit_rpm <: '': the value is not"
refuse op '[event.e]\nwhen = bit_rpm => 1\nsilence = 0.1\n' "6: [event.e]: when = bit_rpm => 1: '=> 1': expected an operator"
refuse hold '[event.e]\nwhen = bit_rpm < 1 for 2rpm\nsilence = 0.1\n' "6: [event.e]: when = bit_rpm < 1 for 2rpm: for '2rpm'"
refuse after 'after = e\n' "5: [check.c]: after = e: no [event.e]"
echo "PASS drillhil test: when events fire deterministically, never-fired reported, after = EVENT, refusals"
