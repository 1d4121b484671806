#!/usr/bin/env bash
# Scenarios in parallel (issue 23 item 10), on the guest's vcan0 as root:
# - `drillhil test --jobs 2` gives the same verdict lines, traces, CSVs and values as --jobs 1,
#   and its JUnit is the same but for the wall times; its buses are its own (a candump on the
#   guest's vcan0 sees none of its frames);
# - `--plan DIR --netns` prints one line per scenario; GNU parallel -j 2 runs them and
#   `--merge DIR` joins their JUnit and values into the --jobs 1 run's (times aside);
# - the stock set (tests/scenarios/*.ini) with --jobs 2 = with --jobs 1, traces and values too;
# - bad uses are refused (exit 2, the option or FILE:LINE named).
set -u
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
T="$BUILD/drillhil test"
tmp=$(mktemp -d)
trap 'kill $dump 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Three short scenarios (a pass, a fail and an xfail), written out of the stock tag-bottom.
for s in a b c; do
    sed -e "s/^name = .*/name = jobs-$s/" -e 's/^duration = .*/duration = 3/' -e 's/^at = 1.5/at = 0.5/' \
        -e 's/^window = 4:8/window = 2:3/' -e '/^\[check.ssi\]/,/^ssi_max/d' \
        tests/scenarios/tag-bottom.ini > "$tmp/$s.ini"
done
sed -i 's/^min = 10/min = 1000/' "$tmp/b.ini"
sed -i -e 's/^min = 10/min = 1000/' -e 's/^\[scenario\]/[scenario]\nexpect = fail\nreason = the bit cannot reach 1000 rpm/' "$tmp/c.ini"
S="$tmp/a.ini $tmp/b.ini $tmp/c.ini"

candump -L vcan0 > "$tmp/host-bus.log" &
dump=$!
rc1=0; $T --junit "$tmp/j1.xml" --values-out "$tmp/v1.json" --out "$tmp/o1" $S > "$tmp/s1.txt" 2>&1 || rc1=$?
before=$(wc -l < "$tmp/host-bus.log")
rc2=0; $T --jobs 2 --junit "$tmp/j2.xml" --values-out "$tmp/v2.json" --out "$tmp/o2" $S > "$tmp/s2.txt" 2>&1 || rc2=$?
sleep 0.3
after=$(wc -l < "$tmp/host-bus.log")
[ "$rc1" = 1 ] || fail "--jobs 1: exit $rc1 (a failed scenario: 1): $(tail -n 5 "$tmp/s1.txt")"
[ "$rc2" = "$rc1" ] || fail "--jobs 2: exit $rc2, --jobs 1: $rc1: $(tail -n 5 "$tmp/s2.txt")"
grep -q '^scenarios: 1 passed, 1 failed, 1 xfailed, 0 xpassed$' "$tmp/s1.txt" || fail "summary: $(tail -n 2 "$tmp/s1.txt")"
diff "$tmp/s1.txt" "$tmp/s2.txt" || fail "--jobs 2 printed otherwise than --jobs 1"
for s in a b c; do
    for f in trace.log trace.csv; do
        cmp -s "$tmp/o1/jobs-$s/$f" "$tmp/o2/jobs-$s/$f" || fail "jobs-$s/$f differs between --jobs 1 and 2"
    done
done
cmp -s "$tmp/v1.json" "$tmp/v2.json" || fail "--values-out differs between --jobs 1 and 2"
[ "$after" = "$before" ] || fail "--jobs 2 put $((after - before)) frames on the guest's own vcan0"
[ "$(grep -c . "$tmp/o2/jobs-a/trace.log")" -gt 100 ] || fail "jobs-a's trace is nearly empty"

same_junit() {
    /usr/bin/python3 - "$1" "$2" <<'PY'
import sys, xml.etree.ElementTree as ET
def canon(e):
    attrs = {k: v for k, v in e.attrib.items() if k != "time"}
    return (e.tag, sorted(attrs.items()), (e.text or "").strip(), [canon(c) for c in e])
a, b = (ET.parse(p).getroot() for p in sys.argv[1:3])
if canon(a) != canon(b):
    sys.exit(f"{sys.argv[1]} and {sys.argv[2]} differ beyond their times")
if len(a.findall("testsuite")) != 3:
    sys.exit("not three testsuites")
PY
}
same_junit "$tmp/j1.xml" "$tmp/j2.xml" || fail "JUnit of --jobs 2"

$T --plan "$tmp/plan" --netns $S > "$tmp/plan.txt" 2> "$tmp/plan.err" || fail "--plan: $(cat "$tmp/plan.err")"
[ "$(wc -l < "$tmp/plan.txt")" = 3 ] || fail "--plan printed $(wc -l < "$tmp/plan.txt") lines for 3 scenarios"
grep -q "^'[^']*/drillhil' test --iface 'vcan0' --netns .* --junit '$tmp/plan/002-jobs-b.xml' " "$tmp/plan.txt" ||
    fail "plan line 2: $(sed -n 2p "$tmp/plan.txt")"
(cd / && parallel -j 2 < "$tmp/plan.txt" > "$tmp/par.txt" 2>&1)
[ "$(grep -c '^scenarios: ' "$tmp/par.txt")" = 3 ] || fail "GNU parallel: $(cat "$tmp/par.txt")"
rc=0; $T --merge "$tmp/plan" --junit "$tmp/j3.xml" --values-out "$tmp/v3.json" > "$tmp/m.txt" 2>&1 || rc=$?
[ "$rc" = 1 ] || fail "--merge of a run with a failure: exit $rc: $(cat "$tmp/m.txt")"
grep -q '^merged 3 files: 3 testsuites, ' "$tmp/m.txt" || fail "--merge said: $(cat "$tmp/m.txt")"
same_junit "$tmp/j1.xml" "$tmp/j3.xml" || fail "merged JUnit"
cmp -s "$tmp/v1.json" "$tmp/v3.json" || fail "merged values differ from --jobs 1's"

# The stock set (issue 23's "Done when"), each scenario with the controller its file names: --jobs 2
# gives the verdicts, traces, CSVs and values of --jobs 1 (wellb-offbottom XFAIL in both)
stock=$(ls tests/scenarios/*.ini)
rc1=0; $T --values-out "$tmp/sv1.json" --out "$tmp/so1" $stock > "$tmp/ss1.txt" 2>&1 || rc1=$?
rc2=0; $T --jobs 2 --values-out "$tmp/sv2.json" --out "$tmp/so2" $stock > "$tmp/ss2.txt" 2>&1 || rc2=$?
[ "$rc1" = 0 ] && [ "$rc2" = 0 ] || fail "stock set: exit $rc1 (--jobs 1), $rc2 (--jobs 2): $(tail -n 3 "$tmp/ss2.txt")"
grep -q '^XFAIL wellb-offbottom ' "$tmp/ss2.txt" || fail "stock set --jobs 2: wellb-offbottom not XFAIL"
diff "$tmp/ss1.txt" "$tmp/ss2.txt" || fail "stock set: --jobs 2 printed otherwise than --jobs 1"
n=0
for d in "$tmp"/so1/*/; do
    name=$(basename "$d")
    for f in trace.log trace.csv; do
        cmp -s "$d$f" "$tmp/so2/$name/$f" || fail "stock $name/$f differs between --jobs 1 and 2"
    done
    n=$((n + 1))
done
[ "$n" = "$(echo "$stock" | wc -w)" ] || fail "stock set: $n scenario directories"
cmp -s "$tmp/sv1.json" "$tmp/sv2.json" || fail "stock set: --values-out differs between --jobs 1 and 2"
echo "stock set: $n scenarios, --jobs 2 = --jobs 1 (verdicts, traces, CSVs, values)"

refused() { # $1 what must be said, the rest the command
    local want=$1 rc=0
    shift
    "$@" > "$tmp/r.out" 2> "$tmp/r.err" || rc=$?
    [ "$rc" = 2 ] && grep -q -- "$want" "$tmp/r.err" || fail "'$*': exit $rc, said: $(cat "$tmp/r.err")"
}
refused "\-\-jobs '0': a whole number 1..64" $T --jobs 0 $S
refused "\-\-jobs 'x'" $T --jobs x $S
refused "\-\-plan prints the runs: not with --jobs" $T --plan "$tmp/p2" --jobs 2 $S
refused "\-\-merge needs --junit FILE" $T --merge "$tmp/plan"
refused "\-\-merge takes no scenario" $T --merge "$tmp/plan" --junit "$tmp/x.xml" $S
mkdir "$tmp/empty"
refused "no JUnit file (\*.xml) in it" $T --merge "$tmp/empty" --junit "$tmp/x.xml"
mkdir "$tmp/bad" && printf '<testsuites>\n  <testsuite name="x" tests="1">\n' > "$tmp/bad/1.xml"
refused "$tmp/bad/1.xml:3: not XML" $T --merge "$tmp/bad" --junit "$tmp/x.xml"
printf '<testsuite name="x" tests="many"/>\n' > "$tmp/bad/1.xml"
refused "$tmp/bad/1.xml:1: <testsuite tests=\"many\">: not a whole number" $T --merge "$tmp/bad" --junit "$tmp/x.xml"
printf '<report/>\n' > "$tmp/bad/1.xml"
refused "the root element is <report>" $T --merge "$tmp/bad" --junit "$tmp/x.xml"
[ ! -e "$tmp/x.xml" ] || fail "a refused --merge left $tmp/x.xml"
refused "\-\-netns: 'a/b' is not an interface name" $T --netns --iface a/b $S
echo "PASS --jobs 2 = --jobs 1 (output, traces, values, JUnit), plan + parallel + merge the same, 10 refusals"
