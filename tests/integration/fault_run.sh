# fault_run.sh - sourced by tests/integration/test_test_faults*.sh (not a test itself): runs stock
# fault scenarios of tests/scenarios/faults on vcan0 in lockstep, with the controller their files
# name, and checks what they share (docs/testing.md, "The fault catalogue"):
#   fault_set XFAILED KIND...   the set exits 0 with XFAILED of them XFAIL, the rest passed, and
#                               fault_effects.py finds each KIND's effect in its trace or CSV
#   fault_again KIND...         a second run gives the same trace byte for byte
. "$(dirname "$0")/scenario_test.sh"

fault_set() {
    local xfailed=$1; shift
    local rc=0
    $T --out "$tmp/out" $(printf 'tests/scenarios/faults/%s.ini ' "$@") >"$tmp/all.out" 2>"$tmp/all.err" || rc=$?
    [ $rc -eq 0 ] || fail "$*: exit $rc: $(cat "$tmp/all.out" "$tmp/all.err")"
    grep -q "^scenarios: $(($# - xfailed)) passed, 0 failed, $xfailed xfailed, 0 xpassed$" "$tmp/all.out" ||
        fail "summary: $(tail -n 3 "$tmp/all.out")"
    echo "faults: $# scenarios, exit 0, $xfailed XFAIL $(grep '^XFAIL' "$tmp/all.out" | cut -d' ' -f2 | tr '\n' ' ')"
    /usr/bin/python3 tests/integration/fault_effects.py "$tmp/out" "$@" || fail "fault effects"
}

fault_again() {
    $T --out "$tmp/again" $(printf 'tests/scenarios/faults/%s.ini ' "$@") >"$tmp/again.out" 2>&1 ||
        fail "again: $(cat "$tmp/again.out")"
    local s
    for s in "$@"; do
        cmp -s "$tmp/out/fault-$s/trace.log" "$tmp/again/fault-$s/trace.log" || fail "$s: traces differ"
    done
    echo "determinism: $*: the same trace twice"
}
