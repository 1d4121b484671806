#!/usr/bin/python3
"""drive-fw --lockstep on vcan0: an identical repeat of the last good TD_FB (the emulator's start
beacon, docs/protocol.md) is no new data: not answered, counted as a duplicate, no fault, no
safe state; the next TD_FB in sequence is answered as usual. A repeat of the counter with other
data is still a REPEATED fault (test_drive_fw_e2e.py)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilpeer import TD_CMD, TD_FB, Bus, DriveFw, answer_each, check_driving, fail, recv_cmd, td_fb  # noqa: E402

DT, N, DUPS = 0.01, 20, 3
bus = Bus([TD_CMD])
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--duration", str(N * DT),
              "--kp", "1000", "--ki", "2000", "--speed-ramp", "inf", "--torque-rate", "inf", "--fb-timeout-ms", "10000"])
fw.wait_line("drive-fw: law=pi")
cmds = answer_each(bus, [td_fb(i, 30.0, 1000.0) for i in range(N // 2)], "before: ")
for _ in range(DUPS):
    bus.send(TD_FB, td_fb(N // 2 - 1, 30.0, 1000.0))
    extra = recv_cmd(bus, 0.3)
    if extra is not None:
        fail(f"a duplicate TD_FB was answered: {extra}")
cmds += answer_each(bus, [td_fb(i, 30.0, 1000.0) for i in range(N // 2, N)], "after: ")
s = check_driving(fw, cmds, "a duplicate")
if s["duplicates"] != str(DUPS) or s["received"] != str(N) or s["rejected"] != "0" or s["stale"] != "0":
    fail(f"summary {s}")
print(f"PASS drive-fw duplicate TD_FB: {DUPS} identical repeats not answered, counted, no fault")
