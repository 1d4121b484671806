#!/bin/bash
# `drillhil stats` in constant memory: a generated trace (build/itests/trace_gen, the
# catalog's cycle) streamed through a pipe, 10^5 and 10^6 frames. The max RSS of
# drillhil (GNU time) must not grow with the trace (at most 256 kB more for 10 x the frames)
# and stay under 16 MB; every frame is counted and every E2E frame is OK. The 10^8-frame
# run is in docs/traces.md (the same command, by hand).
set -u
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
measure() { # N -> "rss_kb frames ok_td_cmd seconds"
    local start=$SECONDS
    "$BUILD/itests/trace_gen" "$1" |
        /usr/bin/time -f '%M' -o "$tmp/rss" "$BUILD/drillhil" stats --dbc dbc/drillstring.dbc --json - > "$tmp/j.json" ||
        { echo "FAIL: stats on $1 frames exited $?"; exit 1; }
    /usr/bin/python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
m = {x["name"]: x for x in j["messages"]}
print(j["frames"], m["TD_CMD"]["e2e"]["OK"] + m["TD_FB"]["e2e"]["OK"],
      sum(v for x in j["messages"] for k, v in x["e2e"].items() if k != "OK"))' "$tmp/j.json" > "$tmp/f"
    echo "$(tail -n 1 "$tmp/rss") $(cat "$tmp/f") $((SECONDS - start))"
}
read -r rss_small frames_small ok_small bad_small t_small <<<"$(measure 100000)"
read -r rss_big frames_big ok_big bad_big t_big <<<"$(measure 1000000)"
echo "10^5 frames: max RSS ${rss_small} kB (${t_small} s); 10^6 frames: max RSS ${rss_big} kB (${t_big} s)"
[ "$frames_small" = 100000 ] && [ "$frames_big" = 1000000 ] || { echo "FAIL: frames counted $frames_small, $frames_big"; exit 1; }
# 5 of every 51 frames of 10 ms cycles: TD_CMD and TD_FB twice per 5 or 6 frames, all OK
[ "$bad_small" = 0 ] && [ "$bad_big" = 0 ] && [ "$ok_big" -gt 350000 ] || { echo "FAIL: E2E: ok=$ok_big faults=$bad_big"; exit 1; }
[ $((rss_big - rss_small)) -le 256 ] || { echo "FAIL: RSS grew from $rss_small to $rss_big kB"; exit 1; }
[ "$rss_big" -lt 16384 ] || { echo "FAIL: RSS $rss_big kB"; exit 1; }
echo "PASS stats in constant memory: RSS ${rss_small} -> ${rss_big} kB for 10 x the frames"
