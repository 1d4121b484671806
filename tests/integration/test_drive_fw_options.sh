#!/usr/bin/env bash
# drive-fw's command line: --help exits 0 and lists every option with a unit or
# default; each bad value exits 2 with a message naming the option; a missing
# interface is a runtime failure (exit 1) naming --iface.
set -u
BUILD=${BUILD:-build}
fw=$BUILD/drive-fw
fail() { echo "FAIL: $*"; exit 1; }
[ -x "$fw" ] || fail "$fw missing (run make)"

help=$("$fw" --help) || fail "--help exit $?"
for o in iface law speed-rpm lockstep dbc string pipe-od pipe-id pipe-length g rho bha-inertia \
         bha-od bha-id bha-length j-td kp ki j-comp kz ft-hz zt-source torque-max torque-rate \
         speed-ramp duration period-ms fb-timeout-ms fb-wait-ms fb-silence-wait-ms start-timeout-ms max-delta auto-reset csv quiet \
         protocol node-id mode master-id; do
    # pure bash matching: every fork is slow in the user-mode-linux guest
    line=
    while IFS= read -r l; do
        case $l in "  --$o "*|"  --$o") line=$l; break ;; esac
    done <<<"$help"
    [ -n "$line" ] || fail "--help does not list --$o"
    case $o in iface|law|lockstep|dbc|string|zt-source|csv|quiet|protocol|mode) ;;
        *) [[ $line == *"["* ]] || fail "--help gives no unit for --$o: $line" ;;
    esac
done

ok=(--iface vcan0 --law pi --speed-rpm 60 --lockstep --start-timeout-ms 1)
# expect_bad OPTION-NAMED-IN-MESSAGE ARGS...
n=0
expect_bad() {
    local name=$1; shift
    local err rc
    err=$("$fw" "$@" 2>&1 >/dev/null); rc=$?
    [ $rc -eq 2 ] || fail "'$*': exit $rc, expected 2 ($err)"
    [[ $err == *"$name"* ]] || fail "'$*': message does not name $name: $err"
    n=$((n + 1))
}
expect_bad --law "${ok[@]/pi/ztorq}"
expect_bad --iface --law pi --speed-rpm 60
expect_bad --speed-rpm --iface vcan0 --law pi
expect_bad --speed-rpm "${ok[@]}" --speed-rpm 1e9
expect_bad --speed-rpm --iface vcan0 --law pi --speed-rpm 12x
expect_bad --j-td "${ok[@]}" --j-td -2900
expect_bad --kp "${ok[@]}" --kp nan
expect_bad --ki "${ok[@]}" --ki -1
expect_bad --kz "${ok[@]}" --kz 1.5
expect_bad --j-comp "${ok[@]}" --j-comp 3000
expect_bad --pipe-od "${ok[@]}" --pipe-od 0
expect_bad --pipe-id "${ok[@]}" --pipe-id 0.2
expect_bad --rho "${ok[@]}" --string field-2dof --rho 7000
expect_bad --string "${ok[@]}" --string granite
expect_bad --zt-source "${ok[@]}" --zt-source guess
expect_bad --torque-max "${ok[@]}" --torque-max inf
expect_bad --overrun "${ok[@]}" --overrun never
expect_bad --torque-rate "${ok[@]}" --torque-rate 0
expect_bad --period-ms "${ok[@]}" --period-ms -10
expect_bad --max-delta "${ok[@]}" --max-delta 15
expect_bad --max-delta "${ok[@]}" --max-delta 1.5
expect_bad --auto-reset "${ok[@]}" --auto-reset -1
expect_bad --bha-length "${ok[@]}" --bha-od 0.2
expect_bad --bha-inertia "${ok[@]}" --bha-inertia 300 --bha-od 0.2 --bha-length 100
expect_bad --duration "${ok[@]}" --duration
expect_bad --lockstep "${ok[@]}" --lockstep=yes
expect_bad --lockstep "${ok[@]}" --lockstep
expect_bad --frobnicate "${ok[@]}" --frobnicate 3
expect_bad --dbc "${ok[@]}" --dbc /nonexistent.dbc
co=("${ok[@]}" --protocol cia402)
expect_bad --protocol "${ok[@]}" --protocol canopen
expect_bad --node-id "${co[@]}" --node-id 0
expect_bad --node-id "${co[@]}" --node-id 128
expect_bad --node-id "${ok[@]}" --node-id 5
expect_bad --mode "${co[@]}" --mode cvs
expect_bad --mode "${ok[@]}" --mode csv
expect_bad --master-id "${co[@]}" --node-id 9 --master-id 9
expect_bad --dbc "${co[@]}" --dbc dbc/drillstring.dbc
expect_bad --max-delta "${co[@]}" --max-delta 2
expect_bad --setpoint "${co[@]}" --setpoint bus
expect_bad --zt-source "${co[@]}" --zt-source torque-sub
expect_bad --fb-wait-ms "${co[@]}" --fb-wait-ms 100
expect_bad --fb-wait-ms "${ok[@]}" --fb-wait-ms 0
expect_bad --fb-silence-wait-ms "${co[@]}" --fb-silence-wait-ms 100

err=$("$fw" --iface nosuch0 --law pi --speed-rpm 60 2>&1 >/dev/null); rc=$?
[ $rc -eq 1 ] || fail "missing interface: exit $rc, expected 1"
[[ $err == *"--iface nosuch0"* ]] || fail "missing interface message: $err"
echo "PASS drive-fw options: --help lists every option; $n bad command lines rejected with exit 2"
