#!/usr/bin/python3
"""The hook on the bus (issue 17): `drillhil run --preset rgd-hook --clock lockstep` on vcan0,
this peer the controller (COAST commands: the preset's top turns at its imposed 60 rpm) and
the operator. AXIAL_STATE, decoded from the catalogue's layout: off bottom (the first 4.5 s)
no WOB and the string's and the BHA's buoyed weight on the hook; the auto-driller lowers the
block, the bit tags bottom and the mean WOB over 20-30 s is its 100 kN setpoint, the hook
carrying its off-bottom load minus the WOB; an EMU_CTRL WOB setpoint of 130 kN at 30 s moves
the mean WOB over 50-65 s to it, the hook load down and the ROP up (the rate drilled from
BIT_Depth at each window's ends). BIT_ROP samples the spiky slip-phase ROP once a period; its
range (1023.75 m/h, issue 25) holds those spikes at 130 kN (470 m/h), so its mean over each window
is the rate drilled to 5 % (with the old 204.75 m/h it clipped: 35.3 m/h against 52.8 at 130 kN)."""
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(__file__))
from hilpeer import AXIAL_STATE, EMU_CTRL, TD_CMD, TD_FB, Bus, emu_ctrl, fail, finish, start_emulator, td_cmd

PERIODS = 6500  # 65 s of 10 ms
STEP_AT = 3000  # the EMU_CTRL of 130 kN before period 3000 (t = 30 s)


def axial(data):
    """AXIAL_STATE 0x202: BIT_WOB 0|18 (2 N), BIT_ROP 18|12 (0.25 m/h), BIT_Depth 30|20 (0.01 m),
    HOOK_Load 50|14 (500 N), Intel."""
    raw = struct.unpack("<Q", data)[0]
    return ((raw & 0x3FFFF) * 2.0, ((raw >> 18) & 0xFFF) * 0.25, ((raw >> 30) & 0xFFFFF) * 0.01,
            ((raw >> 50) & 0x3FFF) * 500.0)


bus = Bus(ids=[TD_FB, AXIAL_STATE])
emu = start_emulator("--preset", "rgd-hook", "--clock", "lockstep", "--quiet")
rows = []  # (t, wob, rop, depth, hook) after each period
if bus.recv_id(TD_FB, 20) is None:  # the emulator's first feedback: it is up
    fail("no TD_FB from drillhil run")
latest = None
for k in range(PERIODS):
    if k == STEP_AT:
        bus.send(EMU_CTRL, emu_ctrl(0, wob_n=130000, seq=1))  # NOP request, new WOB setpoint
    bus.send(TD_CMD, td_cmd(k + 1, 0, 0.0))
    while True:
        got = bus.recv(10)
        if got is None:
            fail(f"no TD_FB for command {k}")
        if got[0] == AXIAL_STATE:
            latest = axial(got[1])
        elif got[0] == TD_FB:
            break
    if latest is None:
        fail("no AXIAL_STATE before TD_FB")
    rows.append(((k + 1) * 0.01,) + latest)
emu.terminate()
rc, out, err = finish(emu)
if rc != 0:
    fail(f"emulator exit {rc}: {err}")


def mean(col, t0, t1):
    vals = [r[col] for r in rows if t0 <= r[0] < t1]
    return sum(vals) / len(vals)


off = [r for r in rows if r[0] < 4.5]
hook_off = mean(4, 0.0, 4.5)
wob_a, hook_a, rop_a = mean(1, 20.0, 30.0), mean(4, 20.0, 30.0), mean(2, 20.0, 30.0)
wob_b, hook_b, rop_b = mean(1, 50.0, 65.0), mean(4, 50.0, 65.0), mean(2, 50.0, 65.0)
tag = next((r[0] for r in rows if r[1] > 0.0), None)


def drilled(t0, t1):
    """m/h from BIT_Depth at the window's ends."""
    d0 = next(r[3] for r in rows if r[0] >= t0)
    d1 = [r[3] for r in rows if r[0] < t1][-1]
    return (d1 - d0) / (t1 - t0) * 3600.0


rate_a, rate_b = drilled(20.0, 30.0), drilled(50.0, 65.0)
print(f"off bottom: WOB max {max(r[1] for r in off):.0f} N, hook {hook_off / 1e3:.1f} kN; tag at {tag} s")
print(f"20-30 s: WOB {wob_a / 1e3:.2f} kN, hook {hook_a / 1e3:.2f} kN, ROP {rop_a:.2f} m/h, drilled {rate_a:.2f} m/h")
print(f"50-65 s (130 kN asked at 30 s): WOB {wob_b / 1e3:.2f} kN, hook {hook_b / 1e3:.2f} kN, ROP {rop_b:.2f} m/h, "
      f"drilled {rate_b:.2f} m/h")
print(f"depth {rows[0][3]:.2f} -> {rows[-1][3]:.2f} m, BIT_ROP max {max(r[2] for r in rows):.2f} m/h")
fails = []
if max(r[1] for r in off) != 0.0 or not 550e3 < hook_off < 565e3:
    fails.append("off bottom: the WOB must be 0 and the hook carry about 557 kN")
if tag is None or not 4.5 < tag < 6.0:
    fails.append(f"tag at {tag} s: lowering 0.25 m at 5 cm/s tags at about 5 s")
if abs(wob_a - 100e3) > 3e3 or abs(hook_a - (hook_off - wob_a)) > 2e3:
    fails.append("20-30 s: the mean WOB must be 100 kN and the hook its off-bottom load minus the WOB")
if abs(wob_b - 130e3) > 4e3 or not hook_b < hook_a - 20e3 or not rate_b > 1.2 * rate_a:
    fails.append("the EMU_CTRL setpoint of 130 kN did not move the WOB, the hook load and the ROP")
for what, rop, rate in (("20-30 s", rop_a, rate_a), ("50-65 s", rop_b, rate_b)):
    if abs(rop - rate) > 0.05 * rate:
        fails.append(f"{what}: the mean BIT_ROP {rop:.2f} m/h is not the rate drilled {rate:.2f} m/h (5 %)")
if max(r[2] for r in rows) >= 1023.75:
    fails.append("BIT_ROP reached the top of its range (saturated)")
if not rows[-1][3] > rows[0][3] + 0.2:
    fails.append("the depth did not grow")
for m in fails:
    print("FAIL:", m)
if fails:
    sys.exit(1)
print("PASS the hook on the bus: off bottom, tag, the auto-driller at 100 kN, EMU_CTRL's 130 kN")
