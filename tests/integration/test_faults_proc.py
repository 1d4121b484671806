#!/usr/bin/python3
"""Process faults (issue 12, fault injection): the controller frozen, killed and restarted,
the emulator stalled and killed. States and counts only, never latencies (one slow CPU).
1. realtime, drive-fw against `drillhil run --trace`, loop.cmd_timeout 100 periods (1 s,
   well above the slow guest's own hiccups):
   a. drive-fw SIGSTOPped until the emulator says WATCHDOG (TD_FbStatus), then SIGCONT:
      fail-safe, then RUNNING again on its commands (loop.resume=auto);
   b. drive-fw SIGKILLed, then a new drive-fw (its counter starts again): the same;
   c. the emulator SIGSTOPped 2 s while drive-fw keeps sending: no watchdog fault (the
      commands arrived), the stall line counts 100 periods caught up (1 s compressed) and the
      rest skipped (lost), the longest late wake-up >= 1.9 s; under loop.overrun=skip (a
      run of its own) none caught up, every missed period skipped;
   the summary counts exactly 2 watchdog trips and the trace shows both (decoded).
2. lockstep: drive-fw frozen 1.5 s: simulated time stands still (no TD_FB meanwhile), no
   watchdog fault, every command answered, the run reaches --duration; drive-fw SIGKILLed:
   the emulator holds its time until --timeout (exit 3).
3. the emulator SIGKILLed mid-run (lockstep, a scripted controller): its trace ends with a
   whole line, decodes, and holds every command received."""
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(__file__))
from hilpeer import (BUILD, TD_CMD, TD_FB, Bus, DriveFw, fail, finish, parse_fb, start_emulator,  # noqa: E402
                     summary_fields, td_cmd)

DRILLHIL = os.path.join(BUILD, "drillhil")
OK, WATCHDOG = 0, 1


class Watch:
    """Every TD_FB status on the bus, in order, from a thread (the bus is read while we act)."""

    def __init__(self):
        self.bus = Bus(ids=[TD_FB])
        self.statuses = []
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop:
            got = self.bus.recv(0.2)
            if got is not None:
                self.statuses.append(parse_fb(got[1])[2])

    def wait(self, want, after, count=1, timeout=60):
        """Index just past `count` consecutive statuses `want` seen after index `after`."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            run = 0
            for i in range(after, len(self.statuses)):
                run = run + 1 if self.statuses[i] == want else 0
                if run >= count:
                    return i + 1
            time.sleep(0.05)
        fail(f"no {count} TD_FbStatus {want} in a row within {timeout} s (statuses since: "
             f"{self.statuses[after:][-40:]})")

    def close(self):
        self.stop = True
        self.thread.join(5)
        self.bus.s.close()


def decoded_statuses(trace):
    out = subprocess.run([DRILLHIL, "decode", "--dbc", "dbc/drillstring.dbc", "--signals", "TD_FbStatus", trace],
                         capture_output=True, text=True)
    if out.returncode != 0:
        fail(f"drillhil decode {trace}: exit {out.returncode}: {out.stderr}")
    return [line.split("TD_FbStatus=")[1].split()[0] for line in out.stdout.splitlines() if "TD_FbStatus=" in line]


def episodes(statuses, name):
    return sum(1 for i, s in enumerate(statuses) if s == name and (i == 0 or statuses[i - 1] != name))


def realtime_run(*extra):
    """drive-fw and a realtime emulator on it, each under way; (fw, watch, emu, index past 20 OKs)."""
    fw = DriveFw(FW_ARGS)
    fw.wait_line("drive-fw: law=")
    watch = Watch()
    emu = start_emulator("--preset", "field-2dof", "--clock", "realtime", "--timeout", "300",
                         "--set", "loop.cmd_timeout=100", *extra)
    return fw, watch, emu, watch.wait(OK, 0, count=20)


def stall(emu, watch, i, seconds=2.0):
    """SIGSTOP of the emulator while the controller sends on; (wall time from, to, WATCHDOG seen since i)."""
    emu.send_signal(signal.SIGSTOP)
    t0 = time.time()
    time.sleep(seconds)
    t1 = time.time()
    emu.send_signal(signal.SIGCONT)
    j = watch.wait(OK, i, count=50)
    return t0, t1, WATCHDOG in watch.statuses[i:j]


def realtime_end(fw, watch, emu):
    """SIGTERM to both; (exit status, stdout, stderr, summary fields) of the emulator."""
    emu.terminate()
    rc, out, err = finish(emu, timeout=120)
    watch.close()
    fw.proc.terminate()
    fw.finish(timeout=60)
    return rc, out, err, summary_fields(out, "drillhil run: ")


# --- 1. realtime --------------------------------------------------------------------
tmp = tempfile.mkdtemp()
trace = os.path.join(tmp, "rt.log")
FW_ARGS = ["--law", "pi", "--speed-rpm", "60", "--start-timeout-ms", "60000"]
fw, watch, emu, i = realtime_run("--trace", trace)
fw.proc.send_signal(signal.SIGSTOP)                 # a. frozen controller
i = watch.wait(WATCHDOG, i)
fw.proc.send_signal(signal.SIGCONT)
i = watch.wait(OK, i, count=20)
fw.proc.kill()                                      # b. crashed controller, restarted
fw.proc.wait()
i = watch.wait(WATCHDOG, i)
fw = DriveFw(FW_ARGS)
fw.wait_line("drive-fw: law=")
i = watch.wait(OK, i, count=20)
stall_from, stall_to, stall_watchdog = stall(emu, watch, i)  # c. stalled host, the controller sends on
rc, out, err, s = realtime_end(fw, watch, emu)
print(out, end="")
if rc != 0 or s.get("watchdog_trips") != "2" or s.get("state") != "stopped" or stall_watchdog:
    fail(f"realtime: exit {rc}, watchdog_trips {s.get('watchdog_trips')}, state {s.get('state')}, WATCHDOG during "
         f"the stall {stall_watchdog}: expected 0, 2 (freeze, kill), stopped, False\n{out}{err}")
if "caught_up" not in s or int(s["caught_up"]) < 100 or int(s["skipped"]) < 99 or float(s["longest_late"]) < 1.9 \
        or s.get("policy") != "catch-up":
    fail(f"the stall's accounting: {s}: expected catch-up, caught_up >= 100, skipped >= 99, longest_late >= 1.9 s")
# the trace stamps received frames with the kernel's receive time: the commands of the stall
sent_in_stall = sum(1 for line in open(trace)
                    if " 101#" in line and stall_from <= float(line[1:line.index(")")]) <= stall_to)
if sent_in_stall < 50:
    fail(f"only {sent_in_stall} TD_CMD arrived during the 2 s stall: the controller did not keep sending")
told = (f"{sent_in_stall} commands arrived in the stall, caught_up={s['caught_up']} skipped={s['skipped']} "
        f"longest_late={s['longest_late']} s")
st = decoded_statuses(trace)
if episodes(st, "WATCHDOG") != 2:
    fail(f"the trace shows {episodes(st, 'WATCHDOG')} WATCHDOG episodes in TD_FB, expected 2")

# --- 1d. the same stall under loop.overrun=skip ----------------------------------------
fw, watch, emu, i = realtime_run("--set", "loop.overrun=skip")
_, _, stall_watchdog = stall(emu, watch, i)
rc, out, err, s = realtime_end(fw, watch, emu)
if rc != 0 or s.get("watchdog_trips") != "0" or stall_watchdog or s.get("policy") != "skip" \
        or s.get("caught_up") != "0" or int(s.get("skipped", "0")) < 195 or float(s.get("longest_late", "0")) < 1.9:
    fail(f"stall under skip: exit {rc}, {s}, WATCHDOG during the stall {stall_watchdog}: expected 0, no trip, "
         f"policy=skip caught_up=0 skipped >= 195 longest_late >= 1.9 s\n{out}{err}")
told += f"; under skip: caught_up=0 skipped={s['skipped']}"

# --- 2. lockstep ----------------------------------------------------------------------
PERIODS = 200
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--duration", str(PERIODS * 0.01),
              "--start-timeout-ms", "60000", "--fb-timeout-ms", "20000"])
fw.wait_line("drive-fw: law=")
watch = Watch()
emu = start_emulator("--preset", "field-2dof", "--clock", "lockstep", "--duration", str(PERIODS * 0.01),
                     "--timeout", "120")
i = watch.wait(OK, 0, count=50)
fw.proc.send_signal(signal.SIGSTOP)
time.sleep(0.3)  # the exchange under way settles
frozen_at = len(watch.statuses)
time.sleep(1.5)
during = len(watch.statuses) - frozen_at
fw.proc.send_signal(signal.SIGCONT)
rc, out, err = finish(emu, timeout=120)
frc = fw.finish(timeout=60)
watch.close()
s, fs = summary_fields(out, "drillhil run: "), fw.summary()
accepted = int(s["commands"]) - int(s["rejected"])
if rc != 0 or frc != 0 or during != 0 or s["watchdog_trips"] != "0" or accepted != PERIODS or fs["stale"] != "0":
    fail(f"lockstep freeze: exits {rc}/{frc}, {during} TD_FB while frozen, watchdog_trips {s['watchdog_trips']}, "
         f"accepted {accepted}, drive-fw stale {fs['stale']}: expected 0/0, 0, 0, {PERIODS}, 0\n{out}{err}")
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--start-timeout-ms", "60000"])
fw.wait_line("drive-fw: law=")
watch = Watch()
emu = start_emulator("--preset", "field-2dof", "--clock", "lockstep", "--timeout", "10")
i = watch.wait(OK, 0, count=50)
fw.kill()
# In lockstep no period runs without a command: the time holds at the last command the
# controller sent before it died (it may have sent one after the watcher's last TD_FB, and
# the watcher may lag behind the bus: so the count is taken at the end, not at the kill).
seen_at_kill = len(watch.statuses)
rc, out, err = finish(emu, timeout=60)
watch.close()
held = len(watch.statuses)
s = summary_fields(out, "drillhil run: ")
commands = int(s["commands"]) - int(s["rejected"])
beacon = re.search(r"time-0 frames repeated (\d+) times", out)  # repeats of TD_FB at time 0
repeats = int(beacon.group(1)) if beacon else 0
if rc != 3 or abs(float(s["sim_time"]) - 0.01 * commands) > 0.0005 or held != commands + 1 + repeats \
        or held < seen_at_kill or s["watchdog_trips"] != "0":
    fail(f"lockstep kill: exit {rc}, sim_time {s['sim_time']}, commands {commands}, TD_FB {seen_at_kill} at the kill "
         f"and {held} in all, watchdog_trips {s['watchdog_trips']}: expected 3, the time of the last command "
         f"(TD_FB = commands + 1 + {repeats} beacon repeats), 0\n{out}{err}")

# --- 3. the emulator SIGKILLed ------------------------------------------------------------
trace = os.path.join(tmp, "killed.log")
bus = Bus(ids=[TD_FB])
emu = start_emulator("--preset", "field-2dof", "--clock", "lockstep", "--trace", trace)
if bus.recv_id(TD_FB, 20) is None:
    fail("no time-0 TD_FB")
N = 60
for k in range(N):
    bus.send(TD_CMD, td_cmd(k + 1, 1, 2000.0))
    if bus.recv_id(TD_FB, 20) is None:
        fail(f"no TD_FB for command {k + 1}")


def traced_commands():
    with open(trace, "rb") as f:
        return sum(1 for line in f.read().splitlines() if b" 101#" in line)


# killed between periods: the trace is written once a period, after its frames are sent, so the
# last TD_FB can be on the bus before its period is in the file (CI once: 59 of 60)
deadline = time.monotonic() + 20
while traced_commands() < N and time.monotonic() < deadline:
    time.sleep(0.05)
emu.kill()
emu.wait()
data = open(trace, "rb").read()
lines = data.decode().splitlines()
cmds = sum(1 for line in lines if " 101#" in line)
dec = subprocess.run([DRILLHIL, "decode", "--dbc", "dbc/drillstring.dbc", trace], capture_output=True, text=True)
whole = data.endswith(b"\n")
if not whole or dec.returncode != 0 or len(dec.stdout.splitlines()) != len(lines) or cmds != N:
    fail(f"trace after SIGKILL: ends with a newline {whole}, decode exit {dec.returncode} "
         f"({len(dec.stdout.splitlines())} of {len(lines)} lines; {dec.stderr}), TD_CMD lines {cmds} of {N}")
print(f"PASS process faults: realtime freeze and kill of drive-fw -> 2 watchdog trips, both in the trace, "
      f"recovered each time; a 2 s stall of the emulator -> no fault, {told}; lockstep: "
      f"time held while drive-fw was frozen or dead; SIGKILL of the emulator: {len(lines)} whole trace lines decoded")
