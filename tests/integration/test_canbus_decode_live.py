#!/usr/bin/python3
"""Live decoding: `candump -L vcan0 | drillhil decode --dbc dbc/drillstring.dbc --line-buffered`
prints each frame as it arrives (a pipe is block-buffered without the option), with E2E verdicts,
while candump keeps running."""
import os
import select
import socket
import struct
import subprocess
import sys
import time

IFACE = os.environ.get("DRILLHIL_IFACE", "vcan0")
BUILD = os.environ.get("BUILD", "build")
enc = subprocess.run([os.path.join(BUILD, "itests", "dbc_encode"), "dbc/drillstring.dbc"], capture_output=True,
                     text=True, check=True,
                     input="TD_FB TD_FbCounter=3 TD_FbStatus=0 TD_Speed=120.5 TD_Torque=-2500.125\n"
                           "TD_FB TD_FbCounter=4 TD_FbStatus=1 TD_Speed=121 TD_Torque=0\n")
frames = [ln.split()[2] for ln in enc.stdout.splitlines()]
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.bind((IFACE,))


def send(text):
    ident, data = text.split("#")
    d = bytes.fromhex(data)
    s.send(struct.pack("=IB3x8s", int(ident, 16), len(d), d.ljust(8, b"\0")))


class Lines:
    """Lines of a pipe with a timeout. select() sees only the fd, so the lines are split here,
    not in a buffered reader that could hold a complete line select() does not know about."""

    def __init__(self, fd):
        self.fd, self.buf = fd, b""

    def next(self, timeout):
        deadline = time.monotonic() + timeout
        while b"\n" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.fd], [], [], left)[0]:
                return None
            chunk = os.read(self.fd, 4096)
            if not chunk:
                return None
            self.buf += chunk
        line, _, self.buf = self.buf.partition(b"\n")
        return line.decode()


pipe = subprocess.Popen(f"candump -L {IFACE} | {BUILD}/drillhil decode --dbc dbc/drillstring.dbc --line-buffered",
                        shell=True, stdout=subprocess.PIPE, start_new_session=True)
lines = Lines(pipe.stdout.fileno())
try:
    deadline = time.monotonic() + 30
    while True:  # candump gives no readiness signal: probe with an unknown ID until it shows
        send("7EE#55")
        line = lines.next(0.2)
        if line is not None and "7EE#55" in line:
            break
        if time.monotonic() > deadline:
            print("FAIL: no probe line from the pipe")
            sys.exit(1)
    got = []
    for f in frames:
        send(f)
        while True:  # each line must come while candump is still running
            line = lines.next(10)
            if line is None:
                print("FAIL: no decoded line for", f, "- output not flushed per line?")
                sys.exit(1)
            if "7EE#55" not in line:
                got.append(line.strip())
                break
finally:
    os.killpg(pipe.pid, 15)
    pipe.wait()
want = ["TD_FB TD_FbCRC=", "TD_FbCounter=3 TD_FbStatus=OK TD_Speed=120.50 rpm TD_Torque=-2500.125 N.m E2E=OK",
        "TD_FbCounter=4 TD_FbStatus=WATCHDOG TD_Speed=121.00 rpm TD_Torque=0.000 N.m E2E=OK"]
if len(got) != 2 or want[0] not in got[0] or want[1] not in got[0] or want[2] not in got[1]:
    print("FAIL: decoded", got)
    sys.exit(1)
print("PASS live decode:", *got, sep="\n")
