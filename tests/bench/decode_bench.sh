#!/bin/bash
# Decode speed: `drillhil decode --csv` against canmatrix (python3-canmatrix) on the same large
# DBC and trace. tests/bench/decode_gen.py writes a DBC of MESSAGES messages (~6 signals each:
# Intel/Motorola, signed, scaled, multiplexed; standard and extended IDs) and a candump -L trace
# of FRAMES random frames. Both decoders are timed in CPU seconds (user + system: the machine
# may be shared, wall time is shown too); canmatrix decodes every frame to physical values
# (Frame.decode, then phys_value of each signal), drillhil writes its CSV to /dev/null.
# Prints a table; the last line is exactly decode_ratio=X (drillhil frames/s over canmatrix's).
#   MESSAGES (default 360), FRAMES (default 1000000), CM_FRAMES (canmatrix decodes the first
#   CM_FRAMES frames of the trace; default all of them).
set -eu
BUILD=${BUILD:-build}
D=$BUILD/drillhil
MESSAGES=${MESSAGES:-360}
FRAMES=${FRAMES:-1000000}
CM_FRAMES=${CM_FRAMES:-$FRAMES}
here=$(cd "$(dirname "$0")" && pwd)
[ -x "$D" ] || { echo "decode_bench: $D not built (make all)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 "$here/decode_gen.py" "$tmp/big.dbc" "$tmp/big.log" "$MESSAGES" "$FRAMES" 2> "$tmp/gen.txt"
/usr/bin/python3 - "$D" "$tmp/big.dbc" "$tmp/big.log" "$CM_FRAMES" "$(cat "$tmp/gen.txt")" <<'PY'
import contextlib, io, os, resource, subprocess, sys, time

drillhil, dbc, log, cm_frames, what = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


frames = sum(1 for _ in open(log))
c0, w0 = child_cpu(), time.monotonic()
with open(os.devnull, "w") as null:
    rc = subprocess.run([drillhil, "decode", "--csv", "--dbc", dbc, log], stdout=null).returncode
d_cpu, d_wall = child_cpu() - c0, time.monotonic() - w0
if rc != 0:
    sys.exit(f"decode_bench: drillhil decode exited {rc}")

with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
    import canmatrix.formats  # which prints "... is not supported"
    db = canmatrix.formats.loadp_flat(dbc)
by_id = {(f.arbitration_id.id, f.arbitration_id.extended): f for f in db.frames}
n = values = 0
p0, w0 = time.process_time(), time.monotonic()
with open(log) as fh:
    for line in fh:
        if n >= cm_frames:
            break
        ident, data = line.split()[2].split("#")
        f = by_id.get((int(ident, 16), len(ident) == 8))
        if f is not None:
            values += len([s.phys_value for s in f.decode(bytes.fromhex(data)).values()])
        n += 1
c_cpu, c_wall = time.process_time() - p0, time.monotonic() - w0
d_rate, c_rate = frames / d_cpu, n / c_cpu
print(f"decode bench: {what}")
print(f"{'decoder':<28} {'frames':>9} {'cpu s':>8} {'wall s':>8} {'frames/s (cpu)':>15}")
print(f"{'drillhil decode --csv':<28} {frames:>9} {d_cpu:>8.2f} {d_wall:>8.2f} {d_rate:>15.0f}")
print(f"{'canmatrix Frame.decode':<28} {n:>9} {c_cpu:>8.2f} {c_wall:>8.2f} {c_rate:>15.0f}")
print(f"decode_ratio={d_rate / c_rate:.1f}")
PY
