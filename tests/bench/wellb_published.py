#!/usr/bin/python3
"""Off-bottom stick-slip of Well B against Aarsnes & Shor's published model: `drillhil batch
--preset wellb-offbottom` and the independent numpy peer of their code (wellb_peer.py), 60 s
from rest, compared over 30-60 s: stick-slip period within 10 %, maximum bit speed and motor
torque peak-to-peak within 15 %, and the bit sticks in both (a fifth of the time or more below
0.1 rad/s). Needs no bus."""
import csv
import os
import subprocess
import sys
import tempfile

BUILD = os.environ.get("BUILD", "build")
HERE = os.path.dirname(os.path.abspath(__file__))
DURATION = 60.0


def metrics(rows):
    """Period [s] (mean of the bit's upward crossings of 2 rad/s), bit maximum, torque p-p, stuck share."""
    sel = [r for r in rows if r[0] >= 30.0]
    up = [b[0] for a, b in zip(sel, sel[1:]) if a[2] < 2.0 <= b[2]]
    if len(up) < 3:
        return None
    period = (up[-1] - up[0]) / (len(up) - 1)
    tm = [r[3] for r in sel]
    stuck = sum(1 for r in sel if abs(r[2]) < 0.1) / len(sel)
    return period, max(r[2] for r in sel), max(tm) - min(tm), stuck


def read(path, cols):
    with open(path) as f:
        return [tuple(float(x[c]) for c in cols) for x in csv.DictReader(f)]


def main():
    work = tempfile.mkdtemp()
    ours = os.path.join(work, "ours.csv")
    peer = os.path.join(work, "peer.csv")
    subprocess.run([os.path.join(BUILD, "drillhil"), "batch", "--preset", "wellb-offbottom", "--duration",
                    str(DURATION), "--csv", ours], check=True, stdout=subprocess.DEVNULL)
    with open(peer, "w") as f:
        subprocess.run(["/usr/bin/python3", os.path.join(HERE, "wellb_peer.py"), "--duration", str(DURATION)],
                       check=True, stdout=f)
    cols = ("t", "omega_top", "omega_bit", "torque_motor")
    a, b = metrics(read(ours, cols)), metrics(read(peer, cols))
    if a is None or b is None:
        print("FAIL: no stick-slip cycle (ours %s, peer %s)" % (a, b))
        return 1
    print("wellb-offbottom vs published model, 30-60 s:")
    names = ("period s", "bit max rad/s", "torque p-p N.m", "stuck share")
    for n, x, y in zip(names, a, b):
        print("  %-15s ours %10.4g  peer %10.4g  (%+.1f %%)" % (n, x, y, 100.0 * (x / y - 1.0)))
    ok = abs(a[0] / b[0] - 1) < 0.10 and abs(a[1] / b[1] - 1) < 0.15 and abs(a[2] / b[2] - 1) < 0.15
    ok = ok and a[3] >= 0.2 and b[3] >= 0.2
    print("PASS" if ok else "FAIL: outside the tolerances")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
