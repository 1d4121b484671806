#!/usr/bin/python3
"""drive-fw --lockstep on vcan0 when the feedback stops: each TD_FB not there after --fb-wait-ms
(then --fb-silence-wait-ms) of wall time lets its period run on the last measurement (one
TD_CMD, so the pair cannot deadlock); after --fb-timeout-ms counted in periods (30 ms = 3 periods) without a TD_FB the
feedback is stale: the safe state (one line) and the torque ramping to zero, one TD_CMD per
wait, until --duration periods are sent; exit 0. Without any TD_FB it gives up after
--start-timeout-ms with exit 1. Wall-clock is only an upper bound here."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilpeer import TD_CMD, Bus, DriveFw, answer_each, check_sequence, fail, recv_cmd, td_fb  # noqa: E402

GOOD, HELD, STALE, SAFE_STEP = 10, 2, 3, 200.0
bus = Bus([TD_CMD])
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--duration", str((GOOD + HELD + STALE) * 0.01),
              "--fb-timeout-ms", str((HELD + 1) * 10), "--fb-wait-ms", "300", "--fb-silence-wait-ms", "200", "--kp", "1000", "--ki", "2000",
              "--speed-ramp", "inf", "--torque-rate", "inf"])
fw.wait_line("drive-fw: law=pi")
cmds = answer_each(bus, [td_fb(i, 30.0, 0.0) for i in range(GOOD)])
# now silence: each further TD_CMD comes after a wait
for i in range(HELD + STALE):
    c = recv_cmd(bus, 30)
    if c is None:
        fail(f"no TD_CMD after silent period {i}")
    cmds.append(c)
rc = fw.finish()
if rc != 0:
    fail(f"drive-fw exit {rc}: {fw.err}")
check_sequence(cmds)
safe = [ln for ln in fw.out if "SAFE STATE" in ln]
t_safe = (GOOD + HELD) * 0.01
if len(safe) != 1 or f"stale TD_FB (none for {HELD + 1} periods)" not in safe[0] or f"t={t_safe:.3f} s" not in safe[0]:
    fail(f"safe-state line: {safe}")
held = cmds[GOOD - 1:GOOD + HELD]
if not all(b.torque > a.torque for a, b in zip(held, held[1:])):
    fail(f"the periods before the timeout do not run the law on the last measurement: {held}")
prev = cmds[GOOD + HELD - 1].torque
if prev < STALE * SAFE_STEP:
    fail(f"torque {prev} too small to see the ramp")
for k in range(GOOD + HELD, GOOD + HELD + STALE):
    if abs(cmds[k].torque - (prev - SAFE_STEP)) > 0.01:
        fail(f"stale TD_CMD #{k}: torque {cmds[k].torque}, expected {prev - SAFE_STEP}")
    prev = cmds[k].torque
s = fw.summary()
if s["stale"] != str(STALE) or s["sent"] != str(GOOD + HELD + STALE) or s["safe_entries"] != "1":
    fail(f"summary {s}")

# no emulator at all
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--start-timeout-ms", "500"])
rc = fw.finish()
if rc != 1 or "--start-timeout-ms" not in fw.err:
    fail(f"without TD_FB: exit {rc}, stderr {fw.err!r}")
if recv_cmd(bus, 0.3) is not None:
    fail("TD_CMD sent in lockstep before any TD_FB")
print(f"PASS drive-fw stale feedback: {HELD} periods held, safe at t={t_safe:.2f} s, torque ramped to {prev} N.m; "
      "start timeout exit 1")
