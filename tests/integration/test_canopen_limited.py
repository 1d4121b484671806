#!/usr/bin/python3
"""Statusword bit 11 (internal limit active) follows the plant's top drive (issue 25 item 5):
drillhil run --protocol cia402 --clock sync on field-wave off bottom with the motor rated
motor.torque_max = 5 kN.m, the Python master on python-can raw frames (canopen_master.py, no
drillhil code), mode 10 (CST), 0x6072 = 1000 per mille (no clamp by the node itself).

A target torque 0x6071 of 12 kN.m is clipped by the drive's envelope (TD_FbStatus LIMITED on the
DBC path): bit 11 in every period's TPDO1; 3 kN.m lies inside the envelope: bit 11 clear in every
period after the first; 0x6072 = 40 per mille (below the 3 kN.m) clamps it again: bit 11 set (the
node's own limit, as before). Without the tie to the plant, the first phase had no bit 11."""
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(__file__))
from canopen_master import Master, SdoAbort, by_id, expect_bootup, fail, start_node, stop_node  # noqa: E402

N = 9
BIT11 = 0x0800
PERIODS = 50


def statuswords(m, n):
    """TPDO1's statusword of each of n periods."""
    out = []
    for _ in range(n):
        t1 = by_id(m.sync(), 0x180 + N)
        if len(t1) != 1:
            fail(f"one TPDO1 per SYNC expected, got {t1}")
        out.append(struct.unpack_from("<H", t1[0])[0])
    return out


def per_mille(m, torque_nm):
    rated_mnm = struct.unpack("<I", m.upload(0x6076))[0]
    return round(torque_nm * 1e6 / rated_mnm)


master = Master(N)
proc = start_node(N, "--preset", "field-wave", "--set", "bit.wob=0", "--set", "motor.torque_max=5000")
try:
    expect_bootup(master)
    master.download(0x1017, 0, 0, 2)
    master.download(0x6060, 0, 10, 1)
    master.download(0x6072, 0, 1000, 2)
    master.download(0x6071, 0, 0, 2)
    master.nmt(0x01)
    for cw in (0x06, 0x07, 0x0F):
        master.download(0x6040, 0, cw, 2)
        master.sync()
    master.download(0x6071, 0, per_mille(master, 12000.0), 2)
    above = statuswords(master, PERIODS)
    master.download(0x6071, 0, per_mille(master, 3000.0), 2)
    inside = statuswords(master, PERIODS)
    master.download(0x6072, 0, 40, 2)
    clamped = statuswords(master, 5)
except SdoAbort as e:
    fail(f"unexpected {e}")
stop_node(proc)
master.close()
enabled = [sw for sw in above + inside + clamped if sw & 0x6F == 0x27]
if len(enabled) != 2 * PERIODS + 5:
    fail(f"not OPERATION ENABLED throughout: statuswords {[hex(sw) for sw in above + inside + clamped]}")
if not all(sw & BIT11 for sw in above):
    fail(f"12 kN.m against a 5 kN.m motor: bit 11 missing in {sum(not sw & BIT11 for sw in above)} of "
         f"{PERIODS} periods: {[hex(sw) for sw in above]}")
if any(sw & BIT11 for sw in inside[1:]):
    fail(f"3 kN.m inside the envelope: bit 11 set in {sum(bool(sw & BIT11) for sw in inside[1:])} periods: "
         f"{[hex(sw) for sw in inside]}")
if not all(sw & BIT11 for sw in clamped):
    fail(f"0x6072 = 40 per mille below the target: bit 11 missing: {[hex(sw) for sw in clamped]}")
print(f"PASS: bit 11 in all {PERIODS} periods of 12 kN.m against the 5 kN.m envelope, in none of the "
      f"{PERIODS - 1} after the first of 3 kN.m, and with 0x6072 clamping (statusword 0x{above[-1]:04X}, "
      f"0x{inside[-1]:04X}, 0x{clamped[-1]:04X})")
