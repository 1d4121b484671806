#!/usr/bin/python3
"""`drillhil stats` on a hand-made trace: its table and its --json give exactly the figures
worked out here from the frames' definition (periods, jitter, gaps, late periods, E2E faults,
DLC mismatches, unknown IDs, error frames, bus-off episodes, bus load over the trace and its
worst 100 ms window with the worst-case bit lengths of Davis et al. 2007); bad lines and bad
usage give exit 2; --help answers."""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilpeer import DRILLHIL, e2e_crc, fail  # noqa: E402

DBC = "dbc/drillstring.dbc"
T0 = 1700000000.0  # epoch-like stamps: the 6-decimal text is exact
BITRATE = 250000


def frame_bits(can_id, nbytes, extended=False):
    g = 54 if extended else 34
    return g + 8 * nbytes + 13 + (g + 8 * nbytes - 1) // 4


def td_cmd(counter, corrupt=False):
    d = bytearray([0, counter & 0xF, 0x10, 0x27, 0, 0, 0xE8, 0x03])
    d[0] = e2e_crc(0x101, d) ^ (0x55 if corrupt else 0)
    return "101#" + d.hex().upper()


# (ms, frame text, bits on the bus or 0 for error frames)
cmd_ms = [0, 10, 20, 40, 50, 61, 70, 80]
cmd_cnt = [0, 1, 2, 4, 4, 5, 5, 6]  # OK OK OK WRONG_SEQUENCE REPEATED BAD_CRC(corrupted) OK OK
frames = [(t, td_cmd(c, corrupt=(i == 5)), frame_bits(0x101, 8)) for i, (t, c) in enumerate(zip(cmd_ms, cmd_cnt))]
frames += [(t, "182#0102030405060708", frame_bits(0x182, 8)) for t in (5, 15, 25)]
frames.append((35, "182#010203040506", frame_bits(0x182, 6)))  # DLC 6, the DBC says 8
frames += [(t, "7AB#CAFE", frame_bits(0x7AB, 2)) for t in (150, 151, 152, 153)]  # unknown ID
frames.append((160, "1FFFFFF0#00", frame_bits(0x1FFFFFF0, 1, True)))  # unknown, extended
frames.append((200, "20000040#0000000000000000", 0))  # bus-off
frames.append((230, "20000100#0000000000000000", 0))  # restarted: a 30 ms episode
frames.append((240, "20000004#0004000000000000", 0))  # controller: rx warning
frames.sort(key=lambda f: f[0])
end_ms = 240

tmp = tempfile.mkdtemp()
trace = os.path.join(tmp, "hand.log")
with open(trace, "w") as f:
    f.write("# a comment line\n")
    for ms, text, _ in frames:
        f.write(f"({T0 + ms / 1000:.6f}) vcan0 {text}\n")


def run(*args, stdin=None):
    p = subprocess.run([DRILLHIL, "stats", *args], capture_output=True, text=True, stdin=stdin)
    return p.returncode, p.stdout, p.stderr


rc, out, err = run("--dbc", DBC, "--bitrate", str(BITRATE), "--json", trace)
if rc != 0:
    fail(f"stats --json exit {rc}: {err}")
j = json.loads(out)

# --- expectations, by hand from the frames above ---------------------------------------
busy_s = sum(b for _, _, b in frames) / BITRATE
want = {"frames": len(frames), "duration_s": end_ms / 1000, "bus_load_pct": 100 * busy_s / (end_ms / 1000),
        "unknown_ids": 5}
bins = [0.0] * (end_ms + 1)
for ms, _, b in frames:
    bins[ms] += b / BITRATE
worst = max(sum(bins[max(0, e - 99):e + 1]) for e in range(end_ms + 1))
want["bus_load_worst_100ms_pct"] = 100 * worst / 0.1
for k, v in want.items():
    if not math.isclose(j[k], v, rel_tol=1e-12, abs_tol=1e-12):
        fail(f"{k}: {j[k]}, by hand {v}")
# the worst window is 0..99 ms: the eight TD_CMD and four TD_POS frames
if not math.isclose(worst, (8 * 135 + 3 * 135 + 115) / BITRATE):
    fail(f"worked example: worst window {worst}")

msgs = {m["name"]: m for m in j["messages"]}
cmd = msgs["TD_CMD"]
periods = [(b - a) / 1000 for a, b in zip(cmd_ms, cmd_ms[1:])]  # 10 10 20 10 11 9 10
mean = sum(periods) / len(periods)
std = math.sqrt(sum((p - mean) ** 2 for p in periods) / len(periods))
checks = [
    ("count", cmd["count"], 8), ("period_mean_s", cmd["period_mean_s"], mean), ("period_std_s", cmd["period_std_s"], std),
    ("period_max_s", cmd["period_max_s"], 0.020), ("period_min_s", cmd["period_min_s"], 0.009),
    ("largest_gap_s", cmd["largest_gap_s"], (end_ms - 80) / 1000),  # from its last frame to the trace's end
    ("largest_gap_at", cmd["largest_gap_at"], T0 + 0.080),
    ("late_periods", cmd["late_periods"], 1),  # 20 ms > 1.5 x 10 ms; 11 ms is not
    ("dlc_mismatches", cmd["dlc_mismatches"], 0),
    ("e2e", cmd["e2e"], {"OK": 5, "BAD_CRC": 1, "REPEATED": 1, "WRONG_SEQUENCE": 1}),
    ("e2e_first_at.WRONG_SEQUENCE", cmd["e2e_first_at"]["WRONG_SEQUENCE"], T0 + 0.040),
    ("e2e_first_at.REPEATED", cmd["e2e_first_at"]["REPEATED"], T0 + 0.050),
    ("e2e_first_at.BAD_CRC", cmd["e2e_first_at"]["BAD_CRC"], T0 + 0.061),
    ("TD_POS count", msgs["TD_POS"]["count"], 4), ("TD_POS dlc_mismatches", msgs["TD_POS"]["dlc_mismatches"], 1),
    ("TD_POS largest_gap_s", msgs["TD_POS"]["largest_gap_s"], (end_ms - 35) / 1000),
    ("TD_FB count", msgs["TD_FB"]["count"], 0), ("TD_FB largest_gap_s", msgs["TD_FB"]["largest_gap_s"], end_ms / 1000),
    ("error_frames", j["error_frames"], {"bus-off": 1, "restarted": 1, "controller": 1}),
    ("bus_off.episodes", j["bus_off"]["episodes"], 1), ("bus_off.total_s", j["bus_off"]["total_s"], 0.030),
    ("bus_off.first_at", j["bus_off"]["first_at"], T0 + 0.200),
]
for name, got, exp in checks:
    ok = got == exp if isinstance(exp, dict) or isinstance(exp, int) else math.isclose(got, exp, rel_tol=1e-12, abs_tol=1e-9)
    if not ok:
        fail(f"{name}: {got}, by hand {exp}")
if msgs["TD_POS"]["e2e"] != {"OK": 0, "BAD_CRC": 0, "REPEATED": 0, "WRONG_SEQUENCE": 0}:
    fail(f"TD_POS is not E2E protected: {msgs['TD_POS']['e2e']}")

# --- the table: the same figures ---------------------------------------------------------
with open(trace) as f:
    rc, out, err = run("--dbc", DBC, "--bitrate", str(BITRATE), stdin=f)
if rc != 0:
    fail(f"stats (table) exit {rc}: {err}")
head = out.splitlines()[0]
if f"{len(frames)} frames in 0.240000 s" not in head or f"bus load {want['bus_load_pct']:.2f} %" not in head \
        or f"worst 100 ms {want['bus_load_worst_100ms_pct']:.2f} %" not in head:
    fail(f"table header: {head}")
row = next((ln.split() for ln in out.splitlines() if ln.startswith("0x101 ")), None)
# ID NAME COUNT RATE CYCLE MEAN STD MIN MAX LATE GAP GAP_AT DLC! OK BAD_CRC REPEATED WRONG_SEQ
want_row = ["0x101", "TD_CMD", "8", f"{8 / 0.240:.2f}", "10", f"{mean * 1e3:.3f}", f"{std * 1e3:.3f}", "9.000",
            "20.000", "1", "160.000", f"{T0 + 0.080:.6f}", "0", "5", "1", "1", "1"]
if row != want_row:
    fail(f"table row of TD_CMD:\n  {row}\nby hand:\n  {want_row}")
for line in ("unknown-ID frames: 5", "error frames: 3 (controller 1, bus-off 1, restarted 1)",
             f"bus-off episodes: 1, first at {T0 + 0.2:.6f}, total 0.030000 s, longest 0.030000 s",
             f"E2E faults of TD_CMD: BAD_CRC 1 (first at {T0 + 0.061:.6f}) REPEATED 1 (first at {T0 + 0.05:.6f}) "
             f"WRONG_SEQUENCE 1 (first at {T0 + 0.04:.6f})"):
    if line not in out.splitlines():
        fail(f"table: no line '{line}' in\n{out}")

# --- bad input and usage ----------------------------------------------------------------------
with open(os.path.join(tmp, "bad.log"), "w") as f:
    f.write("(1.000000) vcan0 101#00\n(1.010000) vcan0 1X1#00\n")
rc, out, err = run("--dbc", DBC, "--json", os.path.join(tmp, "bad.log"))
if rc != 2 or f"{tmp}/bad.log:2:" not in err or json.loads(out)["frames"] != 1:
    fail(f"bad line: exit {rc}, stderr {err!r}")
for args, what in ((["--bitrate", "0"], "--bitrate"), (["--e2e-max-delta", "15"], "--e2e-max-delta"),
                   (["--bogus"], "bogus"), ([trace, trace], "more than one TRACE")):
    rc, out, err = run("--dbc", DBC, *args)
    if rc != 2 or what not in err:
        fail(f"stats {args}: exit {rc}, stderr {err!r}")
rc, out, err = run("--dbc", "no/such.dbc", trace)
if rc != 2:
    fail(f"missing DBC: exit {rc}")
rc, out, err = run("--help")
if rc != 0 or "usage: drillhil stats" not in out:
    fail("--help")
print(f"PASS stats: {len(frames)} frames, bus load {j['bus_load_pct']:.4f} %, worst 100 ms "
      f"{j['bus_load_worst_100ms_pct']:.4f} %, TD_CMD std {std * 1e3:.4f} ms, all as worked out by hand")
