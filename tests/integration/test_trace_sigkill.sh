#!/usr/bin/env bash
# The lockstep trace after a SIGKILL (issue 26): drillhil run holds a period's trace lines and
# writes them at the period's end, flushed before every wait. Killed with SIGKILL in the middle
# of a lockstep run against drive-fw, its trace must be the reference run's (the same inputs, not
# killed) up to a period's end: a byte prefix that ends with a newline and is followed in the
# reference by the next period's TD_CMD (0x101) or the final EMU_STATUS (0x301), never a part of a
# period or of a line.
#   1. killed while it waits between periods (drive-fw has sent its 1000 commands and exited):
#      every one of the 1000 periods is in the trace, and only the final EMU_STATUS is missing;
#   2. killed while the periods flow (drive-fw still running).
set -u
fail() { echo "FAIL: $*"; exit 1; }
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
trap 'kill -KILL $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT

fw() { # duration_s log: drive-fw in lockstep, a long wait for each TD_FB (a loaded guest), in the background
    "$BUILD/drive-fw" --iface vcan0 --law pi --speed-rpm 40 --string well-b --lockstep --duration "$1" \
        --start-timeout-ms 30000 --fb-wait-ms 5000 --quiet >"$2" 2>&1 &
    fw_pid=$!
}
killed() { { kill -KILL "$1" && wait "$1"; } 2>/dev/null; }
emu() { # trace
    "$BUILD/drillhil" run --iface vcan0 --clock lockstep --duration 1000 --trace "$1" --quiet >"$1.out" 2>&1 &
    emu_pid=$!
    sleep 0.5 # bound before drive-fw looks for the start beacon (drive-fw waits for it anyway)
}
# waits (at most 30 s) until the trace $1 holds 1000 periods: drive-fw has exited once it sent
# its last command, which the emulator may not have taken yet on a loaded one-CPU guest
all_taken() {
    for _ in $(seq 300); do [ "$(grep -c ' 101#' "$1" 2>/dev/null)" -ge 1000 ] && return 0; sleep 0.1; done
    return 1
}
# whether $1 is a period-end prefix of the reference $2: bytes equal, the next line a new period
period_prefix() {
    local n; n=$(wc -l <"$1")
    [ -s "$1" ] && [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ] || { echo "not ending in a newline"; return 1; }
    cmp -s "$1" <(head -n "$n" "$2") || { echo "not a prefix of the reference"; return 1; }
    local next; next=$(sed -n "$((n + 1))p" "$2")
    case "$next" in
    *' 101#'* | *' 301#'*) return 0 ;;
    *) echo "ends inside a period (next in the reference: $next)"; return 1 ;;
    esac
}

# the reference: 1000 periods, then SIGINT (the final EMU_STATUS written)
emu "$tmp/ref.log"
fw 10 "$tmp/fw_ref.txt"
wait "$fw_pid" || fail "drive-fw (reference): $(cat "$tmp/fw_ref.txt")"
all_taken "$tmp/ref.log" || fail "the reference: $(grep -c ' 101#' "$tmp/ref.log") TD_CMD in the trace after 30 s"
kill -INT "$emu_pid"
wait "$emu_pid" || fail "the reference run: $(cat "$tmp/ref.log.out")"
[ "$(grep -c ' 101#' "$tmp/ref.log")" -eq 1000 ] || fail "the reference has $(grep -c " 101#" "$tmp/ref.log") TD_CMD, not 1000"

# 1. killed between periods
emu "$tmp/idle.log"
fw 10 "$tmp/fw_idle.txt"
wait "$fw_pid" || fail "drive-fw (idle): $(cat "$tmp/fw_idle.txt")"
all_taken "$tmp/idle.log" || fail "killed between periods: $(grep -c ' 101#' "$tmp/idle.log") periods after 30 s"
sleep 0.3 # the emulator waits for the next command: between periods
killed "$emu_pid"
why=$(period_prefix "$tmp/idle.log" "$tmp/ref.log") || fail "killed between periods: the trace $why"
[ "$(grep -c ' 101#' "$tmp/idle.log")" -eq 1000 ] || fail "killed between periods: not all 1000 periods in the trace"
extra=$(tail -n +"$(($(wc -l <"$tmp/idle.log") + 1))" "$tmp/ref.log" | grep -vc ' 301#')
[ "$extra" -eq 0 ] || fail "killed between periods: $extra lines of the periods missing"
echo "ok: killed between periods, the trace holds all 1000 periods ($(wc -l <"$tmp/idle.log") lines)"

# 2. killed while the periods flow
emu "$tmp/flow.log"
fw 100 "$tmp/fw_flow.txt"
for _ in $(seq 100); do [ "$(grep -c ' 101#' "$tmp/flow.log" 2>/dev/null)" -ge 50 ] && break; sleep 0.1; done
killed "$emu_pid"
killed "$fw_pid"
n=$(grep -c ' 101#' "$tmp/flow.log")
[ "$n" -ge 50 ] && [ "$n" -lt 1000 ] || fail "killed while running: $n periods in the trace (want 50..999)"
why=$(period_prefix "$tmp/flow.log" "$tmp/ref.log") || fail "killed while running: the trace $why"
echo "ok: killed while running, the trace ends at the end of period $n"
echo "PASS trace after SIGKILL: complete up to the last finished period"
