#!/usr/bin/env bash
# The fault catalogue on a CANopen bus (issue 23, item 8; docs/testing.md "The fault catalogue"),
# on vcan0 in lockstep: the emulator is CiA 402 node 1 ([scenario] protocol = cia402) and drive-fw
# its CANopen master; the four stock scenarios (heartbeat stop, RPDO loss, EMCY 0x4310, node reset)
# exit 0, each fault's effect is in the candump trace (fault_effects.py: no heartbeat while stopped,
# the node's 0x8250 after the RPDO deadline, the 0x4310 EMCY with the temperature bit, a second
# boot-up and the SDO configuration again), the node reset runs twice to the same trace byte for
# byte, and the CANopen faults are refused where they cannot be, with FILE:LINE.
. "$(dirname "$0")/fault_run.sh"

fault_set 0 canopen-heartbeat-stop canopen-rpdo-loss canopen-emcy canopen-node-reset
fault_again canopen-node-reset

refuse() { # NAME EXPECTED-TEXT: a copy of canopen-emcy.ini edited by sed expression $3
    sed -e "$3" tests/scenarios/faults/canopen-emcy.ini >"$tmp/$1.ini"
    local rc=0
    $T "$tmp/$1.ini" >"$tmp/$1.out" 2>&1 || rc=$?
    [ $rc -eq 2 ] || fail "$1: exit $rc, not 2: $(cat "$tmp/$1.out")"
    grep -q "^$tmp/$1.ini:[0-9]*: .*$2" "$tmp/$1.out" || fail "$1: $(cat "$tmp/$1.out")"
}
refuse on-dbc 'a CANopen fault: the scenario needs protocol = cia402' '/^protocol = cia402$/d'
refuse not-whole 'an error code is a whole number' 's/^emcy = 0x4310$/emcy = 4310.5/'
refuse too-small 'out of range' 's/^emcy = 0x4310$/emcy = 0x0FFF/'
refuse no-sensor 'BIT_STATE is not on a CANopen bus' 's/^emcy = 0x4310$/sensor_dropout = 1/'
refuse reset-value "node_reset" 's/^emcy = 0x4310$/node_reset = 1/'
refuse node-id 'node_id' 's/^node_id = 1$/node_id = 128/'
refuse protocol 'protocol' 's/^protocol = cia402$/protocol = canopen/'
echo "refusals: 7 malformed CANopen scenarios, exit 2 with FILE:LINE"
