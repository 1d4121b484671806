#!/bin/bash
# The wide CSV of a large DBC (issue 26): `drillhil decode --csv` writes the long runs of empty
# cells by writev from a block of commas, between the pieces of its buffer, and flushes when its
# 1024 pieces are used up. A generated DBC of 120 messages (some 700 columns: runs of hundreds of
# commas) and 20 000 frames (many flushes), decoded to a file, to a pipe and line by line, must
# give the same bytes three times, every row as many cells as the header, and the cells of each
# row the values `--format long` (no comma runs) gives for that frame, in the same order.
set -u
BUILD=${BUILD:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
/usr/bin/python3 tests/bench/decode_gen.py "$tmp/big.dbc" "$tmp/big.log" 120 20000 2>/dev/null ||
    fail "decode_gen.py"
D="$BUILD/drillhil decode --dbc $tmp/big.dbc"
$D --csv "$tmp/big.log" >"$tmp/file.csv" || fail "decode --csv to a file"
$D --csv "$tmp/big.log" | cat >"$tmp/pipe.csv" || fail "decode --csv to a pipe"
$D --csv --line-buffered "$tmp/big.log" | cat >"$tmp/line.csv" || fail "decode --csv --line-buffered"
$D --format long "$tmp/big.log" >"$tmp/long.csv" || fail "decode --format long"
cmp -s "$tmp/file.csv" "$tmp/pipe.csv" || fail "the CSV to a pipe differs from the one to a file"
cmp -s "$tmp/file.csv" "$tmp/line.csv" || fail "the line-buffered CSV differs"
/usr/bin/python3 - "$tmp/file.csv" "$tmp/long.csv" <<'PY' || exit 1
import csv, sys
from collections import defaultdict
wide = list(csv.reader(open(sys.argv[1])))
head, rows = wide[0], wide[1:]
longest = max(len(r) for r in rows)
if any(len(r) != len(head) for r in rows):
    sys.exit(f"FAIL: a row of {longest} cells, the header has {len(head)}")
# the long rows of each frame, in order: (t, message) -> [(signal, value)]; rows of one frame are adjacent
frames = []
for t, msg, sig, val, _unit in list(csv.reader(open(sys.argv[2])))[1:]:
    if not frames or frames[-1][0] != (t, msg):
        frames.append(((t, msg), []))
    frames[-1][1].append(val)
known = [r for r in rows if any(c != "" for c in r[2:])]
if len(known) != len(frames):
    sys.exit(f"FAIL: {len(known)} wide rows with values, {len(frames)} frames in the long form")
runs = 0
for r, ((t, msg), vals) in zip(known, frames):
    cells = [c for c in r[2:] if c != ""]
    if (r[0], r[1]) != (t, msg) or cells != vals:
        sys.exit(f"FAIL: row {t} {r[1]}: {cells} against the long form's {msg} {vals}")
    line = ",".join(r)
    runs += line.count("," * 256) > 0
if runs < len(known) // 2:
    sys.exit(f"FAIL: only {runs} rows with a run of 256 commas: the test does not reach the writev path")
print(f"ok: {len(rows)} rows of {len(head)} cells, {runs} with comma runs >= 256, the long form's values")
PY
echo "PASS decode wide CSV: file, pipe and line-buffered identical, cells = the long form's values"
