#!/bin/bash
# `drillhil stats` in constant memory (issue 14): a generated trace (build/itests/trace_gen, the
# catalog's cycle) streamed through a pipe, 10^5 then 10^8 frames (54.5 h of bus time, 4.7 GB of
# candump text). The max RSS of drillhil (GNU time) must not grow with the trace (at most 512 kB
# more for 100 x the frames, the smaller run 10^6 frames: the pages of libc and of the reader's
# rarer paths that a run first touches late vary with the pipe's timing by a few hundred kB, 292 kB
# once in CI against 8-36 kB on an idle host; a leak of one byte a frame would be 100 MB) and stay
# under 16 MB; every frame is counted and every E2E frame
# is OK. On the host: the guest's one slow CPU would need many minutes for 10^8 frames.
# STATS_MEMORY_BIG=N replaces 10^8 (e.g. a quick check by hand).
set -u
BUILD=${BUILD:-build}
small=1000000
big=${STATS_MEMORY_BIG:-100000000}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
measure() { # N -> "rss_kb frames ok_e2e bad_e2e seconds"
    local start=$SECONDS
    "$BUILD/itests/trace_gen" "$1" |
        /usr/bin/time -f '%M' -o "$tmp/rss" "$BUILD/drillhil" stats --dbc dbc/drillstring.dbc --json - > "$tmp/j.json" ||
        { echo "FAIL: stats on $1 frames exited $?" >&2; exit 1; }
    /usr/bin/python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
m = {x["name"]: x for x in j["messages"]}
print(j["frames"], m["TD_CMD"]["e2e"]["OK"] + m["TD_FB"]["e2e"]["OK"],
      sum(v for x in j["messages"] for k, v in x["e2e"].items() if k != "OK"))' "$tmp/j.json" > "$tmp/f"
    echo "$(tail -n 1 "$tmp/rss") $(cat "$tmp/f") $((SECONDS - start))"
}
read -r rss_small frames_small ok_small bad_small t_small <<<"$(measure "$small")" || exit 1
read -r rss_big frames_big ok_big bad_big t_big <<<"$(measure "$big")" || exit 1
echo "$small frames: max RSS ${rss_small} kB (${t_small} s); $big frames: max RSS ${rss_big} kB (${t_big} s)"
[ "$frames_small" = "$small" ] && [ "$frames_big" = "$big" ] || { echo "FAIL: frames counted $frames_small, $frames_big"; exit 1; }
# TD_CMD and TD_FB are 2 of every 5 or 6 frames (EMU_STATUS every 10th cycle): 2/5.1 of them, all OK
[ "$bad_small" = 0 ] && [ "$bad_big" = 0 ] && [ "$ok_big" -gt $((big / 100 * 35)) ] ||
    { echo "FAIL: E2E: ok=$ok_big faults=$bad_big"; exit 1; }
[ $((rss_big - rss_small)) -le 512 ] || { echo "FAIL: RSS grew from $rss_small to $rss_big kB"; exit 1; }
[ "$rss_big" -lt 16384 ] || { echo "FAIL: RSS $rss_big kB"; exit 1; }
echo "PASS stats in constant memory: RSS ${rss_small} -> ${rss_big} kB for $((big / small)) x the frames"
