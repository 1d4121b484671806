#!/usr/bin/python3
"""Lockstep HIL: a scripted PI controller drives 60 s of simulated time, twice.
Each TD_CMD is answered by exactly one TD_FB (plus the messages due), the two
runs give byte-identical frames, every TD_FB passes an independent E2E check,
and `drillhil batch` with drive.source=trace on the recorded commands gives the
same plant response, sample for sample (to the frames' resolution)."""
import csv
import math
import os
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from hilpeer import (TD_CMD, TD_FB, TD_POS, BIT_STATE, EMU_STATUS, Bus, PI, drive_lockstep, fail, finish,
                     start_emulator)

PERIODS = 6000  # 60 s of 10 ms command periods
work = tempfile.mkdtemp()


def one_run(name):
    trace = os.path.join(work, name + ".log")
    bus = Bus(ids=[TD_FB])
    pi = PI(40.0)
    emu = start_emulator("--preset", "field-wave", "--set", "bit.wob=100000", "--clock", "lockstep",
                         "--duration", str(PERIODS * 0.01), "--trace", trace)
    fbs = drive_lockstep(bus, PERIODS, lambda fb: pi.step(fb[3]))
    rc, out, err = finish(emu)
    if rc != 0:
        fail(f"emulator exit {rc}: {err}")
    with open(trace) as f:
        lines = f.read().splitlines()
    return fbs, lines, out


fbs1, trace1, out1 = one_run("a")
fbs2, trace2, _ = one_run("b")

if any(not fb[0] for fb in fbs1):
    fail("a TD_FB failed the independent CRC check")
counters = [fb[1] for fb in fbs1]
if any((b - a) % 16 != 1 for a, b in zip(counters, counters[1:])):
    fail("TD_FB counter does not advance by 1 modulo 16")
if any(fb[2] != 0 for fb in fbs1):
    fail(f"TD_FbStatus not OK: {sorted(set(fb[2] for fb in fbs1))}")

ids = [line.split()[2].split("#")[0] for line in trace1]
n_cmd, n_fb = ids.count("101"), ids.count("181")
if n_cmd != PERIODS or n_fb != n_cmd + 1:
    fail(f"trace has {n_cmd} TD_CMD and {n_fb} TD_FB; expected {PERIODS} and {PERIODS + 1}")
for msg, every in (("182", 1), ("201", 1), ("301", 10)):
    want = PERIODS // every + 1
    if ids.count(msg) != want + (1 if msg == "301" else 0):  # EMU_STATUS: + the final STOPPED
        fail(f"message {msg}: {ids.count(msg)} frames, expected {want}")
if trace1 != trace2:
    diff = next(i for i, (a, b) in enumerate(zip(trace1, trace2)) if a != b)
    fail(f"two runs differ at trace line {diff + 1}: {trace1[diff]!r} vs {trace2[diff]!r}")
if fbs1 != fbs2:
    fail("the controller saw different feedback in the two runs")
# the string was really driven: the top follows 40 rpm at the end
if not 35.0 < fbs1[-1][3] < 45.0:
    fail(f"top speed at 60 s is {fbs1[-1][3]} rpm, expected about 40")
# offline replay of the recorded commands: the plant response the emulator reported
replay = os.path.join(work, "replay.csv")
res = subprocess.run([os.path.join(os.environ.get("BUILD", "build"), "drillhil"), "batch", "--preset", "field-wave",
                      "--set", "bit.wob=100000", "--set", "drive.source=trace",
                      "--set", "drive.trace=" + os.path.join(work, "a.log"), "--duration", str(PERIODS * 0.01),
                      "--csv", replay], capture_output=True, text=True)
if res.returncode != 0:
    fail(f"batch replay exit {res.returncode}: {res.stderr}")
by_ms = {round(float(r["t_s"]) * 1000): r for r in csv.DictReader(open(replay))}
rpm = 30 / math.pi
compared = 0
for line in trace1:
    stamp, _, frame = line.split()
    ident, data = frame.split("#")
    t_ms = round(float(stamp.strip("()")) * 1000)
    if t_ms == 0 or ident not in ("181", "201"):
        continue
    row = by_ms.get(t_ms)
    if row is None:
        fail(f"replay has no sample at t = {t_ms} ms")
    raw = bytes.fromhex(data)
    if ident == "181":  # TD_Speed 0.01 rpm, TD_Torque 0.001 N.m: within half an LSB
        speed = struct.unpack_from("<h", raw, 2)[0] * 0.01
        torque = struct.unpack_from("<i", raw, 4)[0] * 0.001
        if abs(speed - float(row["omega_top_rad_s"]) * rpm) > 0.005 + 1e-9 or \
                abs(torque - float(row["torque_string_nm"])) > 0.0005 + 1e-9:
            fail(f"t={t_ms} ms: TD_FB {speed} rpm {torque} N.m vs replay {float(row['omega_top_rad_s']) * rpm} rpm "
                 f"{row['torque_string_nm']} N.m")
    else:  # BIT_Speed 0.05 rpm
        bit = struct.unpack_from("<h", raw, 0)[0] * 0.05
        if abs(bit - float(row["omega_bit_rad_s"]) * rpm) > 0.025 + 1e-9:
            fail(f"t={t_ms} ms: BIT_Speed {bit} rpm vs replay {float(row['omega_bit_rad_s']) * rpm} rpm")
    compared += 1
if compared != 2 * PERIODS:
    fail(f"compared {compared} frames with the replay, expected {2 * PERIODS}")
print(f"replay: {compared} TD_FB/BIT_STATE frames match drive.source=trace sample for sample")
print(out1.strip())
print(f"PASS lockstep: {n_cmd} commands, {n_fb} feedbacks, two runs identical ({len(trace1)} trace lines)")
