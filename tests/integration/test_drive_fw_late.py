#!/usr/bin/python3
"""drive-fw --lockstep on vcan0: a TD_FB later than --fb-wait-ms (a loaded machine) is not a
fault and does not desynchronise the pair. Its period runs on the last measurement without a
fault (the feedback timeout is counted in periods: 5 by default); when the late TD_FB then
comes, its counter is behind the one that answers the last TD_CMD: dropped (late=1), not
answered, so one TD_CMD stays in flight and the next TD_FB is answered as usual. Before, the
late period was stale (safe state) and the late TD_FB was answered too: two TD_CMD in flight
for the rest of the run."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilpeer import TD_CMD, TD_FB, Bus, DriveFw, answer_each, check_driving, fail, recv_cmd, td_fb  # noqa: E402

DT, GOOD, N = 0.01, 10, 20
bus = Bus([TD_CMD])
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--duration", str(N * DT), "--fb-wait-ms", "200",
              "--kp", "1000", "--ki", "2000", "--speed-ramp", "inf", "--torque-rate", "inf"])
fw.wait_line("drive-fw: law=pi")
cmds = answer_each(bus, [td_fb(i, 30.0, 1000.0) for i in range(GOOD)], "before: ")
held = recv_cmd(bus, 30)  # TD_FB #GOOD is late: after the wait, its period runs without it
if held is None:
    fail("no TD_CMD after --fb-wait-ms")
cmds.append(held)
bus.send(TD_FB, td_fb(GOOD, 30.0, 1000.0))  # the late one, then the answer to the held period's TD_CMD
cmds += answer_each(bus, [td_fb(i, 30.0, 1000.0) for i in range(GOOD + 1, N)], "after: ")
s = check_driving(fw, cmds, "a late TD_FB")
extra = recv_cmd(bus, 0.3)
if extra is not None:
    fail(f"more TD_CMD than periods (the late TD_FB answered?): {extra}")
if s["late"] != "1" or s["sent"] != str(N) or s["stale"] != "0" or s["rejected"] != "0":
    fail(f"summary {s}")
print(f"PASS drive-fw late TD_FB: its period held without a fault, the frame dropped, {N} TD_CMD for {N} periods")
