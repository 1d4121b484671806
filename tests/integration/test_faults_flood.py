#!/usr/bin/python3
"""Floods at bus rate (issue 12, fault injection): drive-fw against `drillhil run` in
lockstep while `cangen -g 0 -m` writes random IDs, lengths, extended, FD and RTR frames
and this peer writes TD_CMD frames with bad CRCs or too short on the command's own ID.
Asserted, as counts (never latencies):
- every valid command answered: the emulator accepted exactly the TD_CMDs drive-fw sent,
  and drive-fw received a good TD_FB for each exchange (none stale, none missing);
- every bad frame counted under its cause: the emulator's rejected_by line against an
  independent recount of what was written on the emulator's IDs (cangen -v, this peer);
- nothing lost unaccounted: frames written on its IDs = frames_in + rx_dropped;
- memory flat: the emulator's VmRSS after the flood within 256 kB of before;
- the trace read back by `drillhil stats` counts the same frames, short ones and bad CRCs."""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from hilpeer import (BUILD, EMU_CTRL, EMU_STATUS, IFACE, TD_CMD, TD_FB, Bus, DriveFw, e2e_crc,  # noqa: E402
                     fail, finish, parse_status, send_flood, start_emulator, summary_fields, td_cmd, vm_rss_kb)

PERIODS = 400
CANGEN_FRAMES = 3000
DRILLHIL = os.path.join(BUILD, "drillhil")
PEER_FRAMES = 2000  # on TD_CMD: every 10th one 4 bytes long (rejected under dlc), the others a bad CRC
SHORT_FRAMES = PEER_FRAMES // 10


def cangen_on(ids, text):
    """The frames cangen -v says it wrote on these IDs that a classic socket's exact filter
    passes: standard, not FD (`##`), not RTR (`#R`). Lines: `  vcan0  123#DE.AD.BE.EF`."""
    hits = []
    for line in text.splitlines():
        parts = line.split()
        if len(parts) != 2 or "#" not in parts[1]:
            continue
        ident, payload = parts[1].split("#", 1)
        if len(ident) == 3 and not payload.startswith(("#", "R")) and int(ident, 16) in ids:
            hits.append((int(ident, 16), bytes.fromhex(payload.replace(".", ""))))
    return hits


def cmd_cause(data):
    """The cause an E2E receiver gives a stranger's frame on TD_CMD (docs/reliability.md, the rules)."""
    if len(data) != 8:
        return "dlc"
    return "crc" if data[0] != e2e_crc(TD_CMD, data) else "other"


trace = os.path.join(tempfile.mkdtemp(), "flood.log")
fw = DriveFw(["--law", "pi", "--speed-rpm", "60", "--lockstep", "--duration", str(PERIODS * 0.01),
              "--start-timeout-ms", "60000", "--fb-timeout-ms", "20000"])
fw.wait_line("drive-fw: law=")
status = Bus(ids=[EMU_STATUS])
emu = start_emulator("--preset", "field-2dof", "--clock", "lockstep", "--duration", str(PERIODS * 0.01),
                     "--timeout", "150", "--trace", trace)
while True:  # the exchange is under way before the flood
    got = status.recv(60)
    if got is None:
        fail("no EMU_STATUS from the emulator")
    if parse_status(got[1])["sim_time"] >= 0.3:
        break
status.s.close()
rss_before = vm_rss_kb(emu.pid)
gen = subprocess.Popen(["cangen", IFACE, "-g", "0", "-m", "-p", "10", "-n", str(CANGEN_FRAMES), "-v"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
bad = [td_cmd(k, 1, 1000.0, corrupt=True) if k % 10 else td_cmd(k, 1, 1000.0)[:4] for k in range(PEER_FRAMES)]
peer_sent = send_flood(TD_CMD, bad)
gen_out, gen_err = gen.communicate(timeout=120)
if gen.returncode != 0:
    fail(f"cangen exited {gen.returncode}: {gen_err}")
rss_after = vm_rss_kb(emu.pid)
rc, out, err = finish(emu, timeout=150)
frc = fw.finish(timeout=60)
s, fs = summary_fields(out, "drillhil run: "), fw.summary()

hits = cangen_on({TD_CMD, EMU_CTRL, TD_FB}, gen_out)
on_cmd = [d for i, d in hits if i == TD_CMD]
on_ctrl = [d for i, d in hits if i == EMU_CTRL]
on_fb = [d for i, d in hits if i == TD_FB]
want = {"dlc": SHORT_FRAMES, "crc": peer_sent - SHORT_FRAMES, "other": 0}
for d in on_cmd:
    want[cmd_cause(d)] += 1
ctrl_bad = sum(1 for d in on_ctrl if len(d) != 8 or d[0] != e2e_crc(EMU_CTRL, d))
written = int(fs["sent"]) + peer_sent + len(on_cmd) + len(on_ctrl)
got_in, dropped = int(s["frames_in"]), int(s["rx_dropped"])
accepted = int(s["commands"]) - int(s["rejected"])  # commands: every frame on the command ID
answers = sum(1 for line in open(trace) if " 181#" in line) - 1  # the time-0 TD_FB answers nothing
good_fb = int(fs["received"]) - int(fs["rejected"])
print(f"drive-fw: {fs}\nemulator: {s}\ncangen on TD_CMD {len(on_cmd)}, EMU_CTRL {len(on_ctrl)}, TD_FB "
      f"{len(on_fb)}; VmRSS {rss_before} -> {rss_after} kB")
if rc != 0 or frc != 0:
    fail(f"exit statuses: emulator {rc}, drive-fw {frc}\n{out}{err}\n{fw.text()}{fw.err}")
if got_in + dropped != written:
    fail(f"written on the emulator's IDs {written}, received {got_in} + dropped {dropped}: "
         f"{written - got_in - dropped} lost unaccounted")
if dropped != 0:
    fail(f"the emulator's receive queue ({s['rx_queue_kb']} kB) dropped {dropped} frames: commands can be lost")
if fs["sent"] != str(PERIODS) or fs["stale"] != "0" or accepted != PERIODS or answers != accepted:
    fail(f"drive-fw sent {fs['sent']} TD_CMD ({fs['stale']} stale), the emulator accepted {accepted} and answered "
         f"{answers}: expected {PERIODS}, 0, {PERIODS}, {PERIODS}")
# A stranger on TD_FB reaches drive-fw: rejected (bad CRC) and, in lockstep, it costs drive-fw
# one period of its own (it answers it with a TD_CMD in the safe state; docs/reliability.md).
if int(fs["rejected"]) != len(on_fb) or good_fb != PERIODS - len(on_fb):
    fail(f"drive-fw rejected {fs['rejected']} TD_FB, good {good_fb}; cangen wrote {len(on_fb)} on TD_FB")
rej = {k: int(s[k]) for k in ("dlc", "crc", "repeated", "sequence", "mode", "range", "limit")}
if rej["dlc"] != want["dlc"] or not want["crc"] <= rej["crc"] <= want["crc"] + want["other"] \
        or sum(rej.values()) != int(s["rejected"]) or int(s["rejected"]) + accepted != int(s["commands"]):
    fail(f"rejected_by {rej} (rejected {s['rejected']}); recount {want}")
if int(s["rejected"]) != len(on_cmd) + peer_sent:
    fail(f"rejected {s['rejected']}: the frames written on TD_CMD by strangers were {len(on_cmd) + peer_sent}")
if not ctrl_bad <= int(s["refused"]) <= len(on_ctrl):
    fail(f"EMU_CTRL strangers {len(on_ctrl)} ({ctrl_bad} short or with a bad CRC), refused {s['refused']}")
if rss_after - rss_before > 256:
    fail(f"VmRSS grew {rss_after - rss_before} kB over the flood ({rss_before} -> {rss_after} kB)")
# The trace, read back by drillhil stats (its own E2E check, the DBC's DLCs), tells the same story.
stats = subprocess.run([DRILLHIL, "stats", "--json", "--dbc", "dbc/drillstring.dbc", trace], capture_output=True,
                       text=True)
if stats.returncode != 0:
    fail(f"drillhil stats on the flood trace: exit {stats.returncode}: {stats.stderr}")
by_name = {m["name"]: m for m in json.loads(stats.stdout)["messages"]}
cmd, fb = by_name["TD_CMD"], by_name["TD_FB"]
if cmd["count"] != int(s["commands"]) or cmd["dlc_mismatches"] != rej["dlc"] or cmd["e2e"]["BAD_CRC"] != rej["crc"] \
        or fb["count"] != answers + 1 or fb["e2e"]["BAD_CRC"] != 0:
    fail(f"the trace read back: TD_CMD {cmd['count']} ({cmd['dlc_mismatches']} short, {cmd['e2e']['BAD_CRC']} bad "
         f"CRC), TD_FB {fb['count']} ({fb['e2e']['BAD_CRC']} bad CRC); the summary: {s}")
print(f"PASS flood: {CANGEN_FRAMES} cangen frames + {peer_sent} bad TD_CMD (CRC, length) at bus rate; {PERIODS} commands "
      f"answered, rejected_by crc={s['crc']} dlc={s['dlc']}, EMU_CTRL refused={s['refused']}, drive-fw rejected "
      f"{fs['rejected']} strangers on TD_FB, frames_in "
      f"{got_in} + rx_dropped {dropped} = {written} written; VmRSS {rss_before} -> {rss_after} kB")
