#!/bin/bash
# `drillhil monitor` is read-only: on a vcan0 where only this test's peer sends (TD_FB
# frames, unknown IDs, an RTR and an FD frame), candump logs exactly the peer's frames,
# from the monitor's start to its SIGINT, while the monitor shows the traffic it saw.
# Any frame of the monitor's own would appear in candump's log as a frame the peer did
# not send.
. "$(dirname "$0")/bus_test.sh"
fail() { echo "FAIL: $*"; exit 1; }

candump -L "$IFACE" > "$tmp/bus.log" &
pids+=($!)
"$BUILD/drillhil" monitor --iface "$IFACE" --dbc dbc/drillstring.dbc --interval 0.2 > "$tmp/mon.txt" 2>&1 &
mon=$!
for _ in $(seq 100); do grep -q '^181 ' "$tmp/mon.txt" && break; sleep 0.1; done
grep -q '^181 ' "$tmp/mon.txt" || fail "the monitor printed no view: $(head -n 5 "$tmp/mon.txt")"

sent=0
for k in $(seq 0 39); do
    cansend "$IFACE" "181#$(printf '%02X' "$k")00000000000000" || fail "cansend"
    sent=$((sent + 1))
done
cansend "$IFACE" 7A5#DEADBEEF && cansend "$IFACE" 123#R && cansend "$IFACE" '456##1112233' || fail "cansend"
sent=$((sent + 3))
seen() { grep -q '^unknown IDs: [1-9][0-9]* frames' "$tmp/mon.txt" && grep -q '^181 *TD_FB .*TD_Speed=' "$tmp/mon.txt"; }
for _ in $(seq 50); do seen && break; sleep 0.1; done
kill -INT $mon
wait $mon
rc=$?
[ $rc = 0 ] || fail "monitor: SIGINT exit $rc"
sleep 0.3
kill "${pids[0]}"
wait "${pids[0]}" 2>/dev/null

logged=$(wc -l < "$tmp/bus.log")
[ "$logged" = "$sent" ] || fail "candump logged $logged frames, the peer sent $sent: $(head -n 3 "$tmp/bus.log")"
extra=$(awk '$3 !~ /^(181#|7A5#|123#R|456##)/' "$tmp/bus.log" | wc -l)
[ "$extra" = 0 ] || fail "$extra frames on the bus that the peer did not send"
seen || fail "the monitor did not show the peer's frames: $(tail -n 12 "$tmp/mon.txt")"
echo "PASS monitor read-only: $sent peer frames, $logged on the bus, none from the monitor"
