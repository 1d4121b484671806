#!/usr/bin/env bash
# Expected failures and scenarios without checks (issue 23, items 1 and 2), on vcan0 in lockstep:
# - the stock set, each scenario with the controller its file names, exits 0: wellb-offbottom,
#   which no shipped law is meant to pass, is XFAIL (JUnit: its checks skipped with the reason);
# - a scenario marked expect = fail that passes is XPASS and fails the run (strict, as pytest's
#   strict xfail): exit 1, a JUnit failure of type xpass;
# - a scenario with no [check.NAME] is refused before anything runs (FILE, exit 2).
. "$(dirname "$0")/scenario_test.sh"

n=$(ls tests/scenarios/*.ini | wc -l)
rc=0; $T --junit "$tmp/stock.xml" tests/scenarios/*.ini >"$tmp/stock.out" 2>"$tmp/stock.err" || rc=$?
[ $rc -eq 0 ] || fail "stock set: exit $rc: $(cat "$tmp/stock.out" "$tmp/stock.err")"
grep -q "^scenarios: $((n - 1)) passed, 0 failed, 1 xfailed, 0 xpassed$" "$tmp/stock.out" ||
    fail "stock set summary: $(tail -n 3 "$tmp/stock.out")"
grep -q '^XFAIL wellb-offbottom ' "$tmp/stock.out" || fail "no XFAIL wellb-offbottom: $(cat "$tmp/stock.out")"
grep -q '^FAIL wellb-offbottom/bit_max' "$tmp/stock.out" || fail "wellb-offbottom's failed check not shown"
/usr/bin/python3 - "$tmp/stock.xml" <<'PY' || fail "stock set JUnit"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.get("failures") == "0" and root.get("errors") == "0", root.attrib
suites = {s.get("name"): s for s in root.findall("testsuite")}
w = suites["wellb-offbottom"]
cases = w.findall("testcase")
assert int(w.get("skipped")) == len(cases) == 3 and w.get("failures") == "0", w.attrib
for c in cases:
    sk = c.find("skipped")
    assert sk is not None and sk.get("message").startswith("xfail: no shipped law"), c.attrib
assert int(root.get("skipped")) == 3, root.attrib
for name, s in suites.items():
    if name != "wellb-offbottom":
        assert s.get("skipped") == "0" and s.get("failures") == "0", (name, s.attrib)
print(f"junit: {len(suites)} suites, wellb-offbottom's {len(cases)} checks skipped as xfail")
PY
echo "stock set: exit 0, $((n - 1)) passed and wellb-offbottom XFAIL"

# XPASS: a scenario that passes under expect = fail fails the run
sed 's/^\[scenario\]$/[scenario]\nexpect = fail\nreason = pretend it is broken/' tests/scenarios/setpoint-step.ini \
    >"$tmp/xpass.ini"
grep -q '^expect = fail$' "$tmp/xpass.ini" || fail "sed did not mark the copy"
rc=0; $T --junit "$tmp/xpass.xml" "$tmp/xpass.ini" >"$tmp/xpass.out" 2>&1 || rc=$?
[ $rc -eq 1 ] || fail "XPASS: exit $rc (want 1): $(cat "$tmp/xpass.out")"
grep -q '^XPASS setpoint-step (expect = fail: pretend it is broken)$' "$tmp/xpass.out" &&
    grep -q '^scenarios: 0 passed, 0 failed, 0 xfailed, 1 xpassed$' "$tmp/xpass.out" ||
    fail "XPASS lines: $(cat "$tmp/xpass.out")"
/usr/bin/python3 - "$tmp/xpass.xml" <<'PY' || fail "XPASS JUnit"
import sys, xml.etree.ElementTree as ET
s = ET.parse(sys.argv[1]).getroot().find("testsuite")
f = [c.find("failure") for c in s.findall("testcase") if c.find("failure") is not None]
assert len(f) == 1 and f[0].get("type") == "xpass" and f[0].get("message") == "XPASS(strict): pretend it is broken"
assert s.get("failures") == "1" and int(s.get("tests")) == len(s.findall("testcase")), s.attrib
PY
echo "XPASS: exit 1, one JUnit failure of type xpass"

# no check: refused before anything runs (the controller does not exist: it is never started)
printf '[scenario]\nduration = 2\n[event.e]\nat = 1\nsilence = 0.5\n' >"$tmp/nocheck.ini"
rc=0; $T --controller /nonexistent "$tmp/nocheck.ini" >"$tmp/nc.out" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "nocheck.ini: no \[check.NAME\] section" "$tmp/nc.out" ||
    fail "no-check scenario: exit $rc: $(cat "$tmp/nc.out")"
echo "PASS drillhil test: expect = fail (XFAIL, strict XPASS), a scenario without checks refused"
