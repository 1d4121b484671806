#!/usr/bin/env bash
# bench_guest.sh OUTDIR - the bus half of make bench, in one guest with vcan0 (run-bench.sh starts
# it through tests/harness/vcan-run). Writes OUTDIR/guest.txt (key=value figures) and the raw
# outputs next to it. Order: the 60 s footprint run and the system-call counts first (while the
# host runs the plant benches: RSS, allocation and call counts do not depend on the CPU's share),
# then, once OUTDIR/host-done exists, the timing runs and the response runs, one program at a time
# on the guest's one CPU.
set -u
out=$1
B=${BUILD:?BUILD: the absolute build directory}
PRIO=${BENCH_PRIO:-80}
LOOP_S=${BENCH_LOOP_S:-30}
FOOT_S=${BENCH_FOOT_S:-60}
PERIOD_S=${BENCH_PERIOD_S:-6}
N_RESP=${BENCH_N_RESP:-10000}
res=$out/guest.txt
: > "$res"
put() { echo "$1" >> "$res"; }
field() { sed -n -E "s/(^|.*[ :])$1=([^ ]*).*/\2/p" "$2" | tail -n 1; }

# footprint: drillhil run realtime at the default 10 ms, driven by drive-fw, under the allocation counter
footprint() {
    "$B/drive-fw" --iface vcan0 --law pi --speed-rpm 40 --string well-b --duration "$((FOOT_S + 5))" --quiet \
        --start-timeout-ms 30000 > "$out/foot_fw.txt" 2>&1 &
    local fw=$!
    /usr/bin/time -f "rss_kib=%M" -o "$out/foot_rss.txt" env LD_PRELOAD="$B/bench/malloc_count.so" \
        MALLOC_COUNT_OUT="$out/foot_malloc.txt" "$B/drillhil" run --iface vcan0 --clock realtime --rt "$PRIO" \
        --duration "$FOOT_S" > "$out/foot_run.txt" 2>&1
    kill "$fw" 2>/dev/null; wait "$fw" 2>/dev/null
    put "rss_kib=$(field rss_kib "$out/foot_rss.txt")"
    put "loop_allocs=$(field loop "$out/foot_malloc.txt")"
    put "foot_commands=$(field commands "$out/foot_run.txt")"
    put "foot_overruns=$(field overruns "$out/foot_run.txt")"
    # where the loop allocated, if it did: function and source line of each call site
    grep '^malloc_count: site' "$out/foot_malloc.txt" 2>/dev/null | while read -r _ _ _ site; do
        addr2line -f -C -e "${site%+*}" "${site##*+}" | paste -sd' '
    done > "$out/foot_sites.txt"
}

# p99 and max of a cyclictest histogram (1 us bins; the bin's upper edge, as sim/latency.h reports)
ct_stats() {
    awk '/^[0-9]/ { n += $2; c[$1 + 0] = $2; if ($2 > 0) hi = $1 + 0 }
         /Overflows:/ { ovf = $NF + 0 }
         /Min Latencies:/ { mn = $NF + 0 } /Max Latencies:/ { mx = $NF + 0 } /Avg Latencies:/ { av = $NF + 0 }
         END { tot = n + ovf; want = 0.99 * tot; s = 0; p99 = -1; p50 = -1
               for (i = 0; i <= hi; i++) { s += c[i]; if (p50 < 0 && s >= 0.5 * tot) p50 = i + 1
                                                     if (p99 < 0 && s >= want) p99 = i + 1 }
               if (p99 < 0) p99 = mx; if (p50 < 0) p50 = mx
               printf "min=%d p50=%d p99=%d max=%d avg=%d n=%d", mn, p50, p99, mx, av, tot }' "$1"
}

# loop timing at one interval [us]: cyclictest, then drillhil run, same interval and priority
# (without cyclictest, Debian's rt-tests, drillhil's side is measured all the same)
timing() {
    local us=$1 tag=$2
    if command -v cyclictest > /dev/null; then
        cyclictest -m -q -t 1 -p "$PRIO" -i "$us" -D "$LOOP_S" -h 100000 > "$out/ct_$tag.txt" 2> "$out/ct_$tag.err"
        put "ct_${tag}: $(ct_stats "$out/ct_$tag.txt")"
    fi
    "$B/drillhil" run --iface vcan0 --clock realtime --rt "$PRIO" --duration "$LOOP_S" \
        --set loop.cmd_period="$(awk "BEGIN { print $us / 1e6 }")" > "$out/dh_$tag.txt" 2>&1
    local lat; lat=$(sed -n 's/.*wake-up latency us: \(.*\) (\([0-9]*\) periods)/\1 n=\2/p' "$out/dh_$tag.txt")
    put "dh_${tag}: $lat overruns=$(field overruns "$out/dh_$tag.txt")"
}

# response of one responder (command line after the name), N_RESP commands from resp_probe
response() {
    local tag=$1 check=$2; shift 2
    "$@" > "$out/resp_${tag}_responder.txt" 2>&1 &
    local pid=$!
    "$B/bench/resp_probe" vcan0 "$N_RESP" $check > "$out/resp_$tag.txt" 2>&1
    kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
    put "resp_${tag}: $(sed -n 's/^resp_probe: //p' "$out/resp_$tag.txt")"
}

# system calls per lockstep command: strace -c -f over two lockstep runs of seed-lab answering
# resp_probe, 100 and 300 commands (--duration 1 and 3); the difference of the totals over the
# 200 commands between (start-up, the start beacon and shutdown cancel out). strace runs in the
# guest (vcan0 exists only there); it slows the run but does not change what is called.
syscalls_total() { awk '$NF == "total" { print $4 }' "$1"; }
calls() {
    local d
    for d in 1 3; do
        "$B/bench/resp_probe" vcan0 100000 > "$out/calls_probe_$d.txt" 2>&1 &
        local pid=$!
        timeout 300 strace -c -f -o "$out/calls_strace_$d.txt" "$B/drillhil" run --iface vcan0 --clock lockstep \
            --preset seed-lab --duration "$d" > "$out/calls_run_$d.txt" 2>&1
        kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
    done
    local n1 n3 c1 c3
    n1=$(field commands "$out/calls_run_1.txt"); n3=$(field commands "$out/calls_run_3.txt")
    c1=$(syscalls_total "$out/calls_strace_1.txt"); c3=$(syscalls_total "$out/calls_strace_3.txt")
    put "calls_per_cmd=$(awk -v a="$c1" -v b="$c3" -v m="$n1" -v n="$n3" \
        'BEGIN { if (n > m && a != "" && b != "") printf "%.2f", (b - a) / (n - m); else print "n/a" }')"
}

# system calls per realtime period with drive-fw sending its TD_CMD every 10 ms: `strace -f` of
# drillhil run over PERIOD_S seconds, each call logged, then tests/bench/strace_periods.py fits the
# calls of each wake-up after the first 10 (its docstring says how, and why not strace -c's total).
# In the default catch-up policy first; when strace held that loop back so far that no wake-up
# could be used (a loaded machine), once more with loop.overrun=skip (strace_periods.py --skip-policy).
calls_period_at() { # POLICY
    local policy=$1
    # drive-fw outlives the run however long strace makes its start (killed after it)
    "$B/drive-fw" --iface vcan0 --law pi --speed-rpm 40 --string well-b --duration 900 --quiet \
        --start-timeout-ms 300000 > "$out/period_fw_$policy.txt" 2>&1 &
    local fw=$!
    timeout 300 strace -f -o "$out/period_strace_$policy.txt" "$B/drillhil" run --iface vcan0 --clock realtime --rt "$PRIO" \
        --set loop.cmd_period=0.01 --set loop.overrun="$policy" --duration "$PERIOD_S" > "$out/period_run_$policy.txt" 2>&1
    kill "$fw" 2>/dev/null; wait "$fw" 2>/dev/null
    /usr/bin/python3 tests/bench/strace_periods.py $([ "$policy" = skip ] && echo --skip-policy) \
        "$out/period_strace_$policy.txt" 10 > "$out/period_calls.txt" 2>&1
    cp "$out/period_calls.txt" "$out/period_calls_$policy.txt" # the reason of an n/a stays
    put "period_calls: overrun=$policy $(grep '^calls_per_period=' "$out/period_calls.txt")"
}
calls_period() {
    calls_period_at catch-up
    [ "$(field calls_per_period "$out/period_calls.txt")" != n/a ] || calls_period_at skip
    put "calls_per_period=$(field calls_per_period "$out/period_calls.txt")"
}

footprint
if command -v strace > /dev/null; then # counted, not timed: they may overlap the host's plant benches as the footprint does
    calls_period
    calls
fi
for _ in $(seq 1 600); do [ -e "$out/host-done" ] && break; sleep 0.5; done
put "$("$B/bench/syscall_cost")" # the guest's cost of a call (docs/performance.md: the native estimate)
timing 10000 10ms
timing 1000 1ms
response echo "" "$B/bench/can_echo" vcan0
response drillhil --check "$B/drillhil" run --iface vcan0 --clock lockstep --preset seed-lab
response pycan --check /usr/bin/python3 tests/bench/pycan_emu.py vcan0
put "guest_done=1"
