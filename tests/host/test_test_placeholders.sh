#!/usr/bin/env bash
# The placeholders of a scenario's controller line (issue 23 item 5, docs/testing.md "Controller"):
# {drive_fw} is the drive-fw next to the drillhil that runs; {string} is drive-fw's string flags
# from the scenario's resolved plant (preset and [plant] overrides), so the stock scenarios write
# no geometry. For each stock scenario that uses {string} the flags are the plant's very numbers
# and agree with the flags the scenarios wrote out by hand before (those took Well B's pipe
# from its published model, 0.146529/0.123024 m, where field-wave's plant has 0.1465/0.123 m:
# within 0.03 %); an override moves them; a plant they cannot describe is refused with the file
# named; --list names the stock set. No bus: --print-controller runs nothing. Under a second.
. "$(dirname "$0")/host_test.sh"
D=$BUILD/drillhil
fw=$(cd "$BUILD" && pwd -P)/drive-fw
# name pipe-od pipe-id pipe-length bha-inertia, as written out by hand before {string}
hand="0.146529 0.123024 500 317.6"
n=0
for f in tests/scenarios/*.ini; do
    grep -q '{string}' "$f" || continue
    n=$((n + 1))
    line=$($D test --print-controller "$f" 2>&1)
    name=$(basename "$f" .ini)
    check "$name: {drive_fw} is $fw" "case \"\$line\" in \"$name: $fw --iface vcan0 \"*) true ;; *) false ;; esac"
    check "$name: {string} is the plant's" "case \"\$line\" in *' --string well-b --pipe-od 0.1465 --pipe-id 0.123 --pipe-length 500 --g 61000000000 --rho 7850 --bha-inertia 317.59172528492417 '*) true ;; *) false ;; esac"
    got=$(echo "$line" | awk '{ for (i = 1; i < NF; i++) if ($i ~ /^--(pipe-od|pipe-id|pipe-length|bha-inertia)$/) printf "%s ", $(i + 1) }')
    check "$name: within 0.03 % of the hand-written flags ($got/ $hand)" \
        "/usr/bin/python3 -c 'import sys; a, b = sys.argv[1].split(), sys.argv[2].split(); sys.exit(not (len(a) == 4 and all(abs(float(x) / float(y) - 1) < 3e-4 for x, y in zip(a, b))))' \"\$got\" \"\$hand\""
done
# every stock scenario but wellb-offbottom (a string of [section.*]: its flags written out)
stock=$(ls tests/scenarios/*.ini | wc -l)
check "$((stock - 1)) stock scenarios use {string} (got $n)" '[ $n -eq $((stock - 1)) ]'

sed 's/^pipe_length = 500$/pipe_length = 800/' tests/scenarios/wob-step.ini > "$work/longer.ini"
line=$($D test --print-controller "$work/longer.ini" 2>&1)
check "[plant] pipe_length = 800: --pipe-length 800 and the BHA unchanged" \
    'case "$line" in *" --pipe-length 800 --g 61000000000 --rho 7850 --bha-inertia 317.59172528492417 "*) true ;; *) false ;; esac'
sed 's/^preset = field-wave$/preset = field-2dof/; /^pipe_length/d' tests/scenarios/wob-step.ini > "$work/lumped.ini"
rc=0; $D test --print-controller "$work/lumped.ini" >"$work/lumped.out" 2>&1 || rc=$?
check "{string} on the 2-DOF plant: exit 2, the file named" \
    '[ $rc -eq 2 ] && grep -q "lumped.ini: \[scenario\] controller: {string}: " "$work/lumped.out"'
$D test --list >"$work/list.out" 2>&1
check "--list: the $stock stock scenarios of the tree, then the fault catalogue's" \
    '[ "$(grep -c " .*/tests/scenarios/[a-z-]*\.ini$" "$work/list.out")" -eq $stock ] && grep -q "^wellb-offbottom " "$work/list.out" &&
     [ "$(grep -c " .*/tests/scenarios/faults/[a-z-]*\.ini$" "$work/list.out")" -eq "$(ls tests/scenarios/faults/*.ini | wc -l)" ] &&
     grep -q "^fault-canopen-node-reset " "$work/list.out"'
rc=0; $D test --list tests/scenarios/wob-step.ini >/dev/null 2>&1 || rc=$?
check "--list with a scenario: exit 2" '[ $rc -eq 2 ]'
[ $fails -eq 0 ] && echo "PASS" || { echo "$fails failed"; exit 1; }
