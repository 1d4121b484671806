#!/usr/bin/python3
"""Off-bottom stick-slip of Well B against Aarsnes & Shor's published model (issue 15): `drillhil
batch --preset wellb-offbottom` and the independent numpy peer of their code (wellb_peer.py), 120 s
from rest, compared over 30-120 s at the published operating point (40 rpm, mu 0.3, kinetic ratio
0.65) and at other operating points of their model (rpm, friction levels): stick-slip period
(the lag of the largest autocorrelation of the bit speed between 2 and 20 s: near the friction
levels where a cycle sometimes splits in two, crossing counts would measure the splits) within
10 %, maximum bit speed and motor
torque peak-to-peak within 15 %, and the bit sticks in both (a tenth of the time or more below
0.1 rad/s). Needs no bus; on the host (the peer needs numpy time the guest does not have)."""
import concurrent.futures
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np

BUILD = os.environ.get("BUILD", "build")
HERE = os.path.dirname(os.path.abspath(__file__))
DURATION = 120.0
T_FROM = 30.0
# (rpm, mu_static, kinetic/static ratio): the published point first
POINTS = ((40, 0.3, 0.65), (30, 0.3, 0.65), (60, 0.3, 0.65), (80, 0.3, 0.65), (40, 0.25, 0.65), (40, 0.3, 0.5))
NAMES = ("period s", "bit max rad/s", "torque p-p N.m", "stuck share")
TOLERANCE = (0.10, 0.15, 0.15)
STUCK_MIN = 0.10


def metrics(rows):
    """Period [s], bit maximum, torque p-p, stuck share over t >= T_FROM; None without stick-slip."""
    sel = np.array([r for r in rows if r[0] >= T_FROM])
    bit = sel[:, 2] - sel[:, 2].mean()
    dt = sel[1, 0] - sel[0, 0]
    auto = np.correlate(bit, bit, "full")[len(bit) - 1:]
    lo, hi = int(round(2.0 / dt)), int(round(20.0 / dt))
    lag = lo + int(np.argmax(auto[lo:hi]))
    if auto[lag] <= 0.0 or not np.any(sel[:, 2] > 2.0):
        return None
    stuck = float(np.mean(np.abs(sel[:, 2]) < 0.1))
    return lag * dt, float(sel[:, 2].max()), float(sel[:, 3].max() - sel[:, 3].min()), stuck


def read(path):
    cols = ("t_s", "omega_top_rad_s", "omega_bit_rad_s", "torque_motor_nm")
    with open(path) as f:
        return [tuple(float(x[c]) for c in cols) for x in csv.DictReader(f)]


def compare(work, point):
    rpm, mu, ratio = point
    tag = "%g-%g-%g" % point
    ours, peer = os.path.join(work, "ours-%s.csv" % tag), os.path.join(work, "peer-%s.csv" % tag)
    subprocess.run([os.path.join(BUILD, "drillhil"), "batch", "--preset", "wellb-offbottom", "--duration",
                    str(DURATION), "--set", "drive.speed_rpm=%g" % rpm, "--set", "string.mu_static=%g" % mu,
                    "--set", "string.mu_kinetic=%.17g" % (mu * ratio), "--csv", ours],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(peer, "w") as f:
        subprocess.run(["/usr/bin/python3", os.path.join(HERE, "wellb_peer.py"), "--duration", str(DURATION),
                        "--rpm", str(rpm), "--mu", str(mu), "--ratio", str(ratio)], check=True, stdout=f)
    return metrics(read(ours)), metrics(read(peer))


def judge(point, a, b):
    print("%g rpm, mu_static %g, mu_kinetic %g x mu_static, %g-%g s:" % (point + (T_FROM, DURATION)))
    if a is None or b is None:
        print("  FAIL: no stick-slip cycle (ours %s, peer %s)" % (a, b))
        return False
    for n, x, y in zip(NAMES, a, b):
        print("  %-15s ours %10.4g  peer %10.4g  (%+.1f %%)" % (n, x, y, 100.0 * (x / y - 1.0)))
    ok = all(abs(x / y - 1.0) < tol for x, y, tol in zip(a, b, TOLERANCE))
    ok = ok and a[3] >= STUCK_MIN and b[3] >= STUCK_MIN
    print("  PASS" if ok else "  FAIL: outside the tolerances")
    return ok


def main():
    work = tempfile.mkdtemp()
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(pool.map(lambda p: compare(work, p), POINTS))
    ok = [judge(p, a, b) for p, (a, b) in zip(POINTS, results)]
    print("%d of %d operating points agree" % (sum(ok), len(ok)))
    return 0 if all(ok) else 1


if __name__ == "__main__":
    sys.exit(main())
