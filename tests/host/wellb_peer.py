#!/usr/bin/python3
"""Independent numpy peer of Aarsnes & Shor's published torsional model (2018, MIT-licensed
code of the Open Source Drilling Community): Well B at MD 2500 m off bottom, Coulomb friction
along the string, the stiff PI every 10 ms on a 1 s filtered setpoint, as their MAIN and
torsionalWaveStep define it (one wave speed sqrt(Gp/rho) in both sections, the damping term
dt * kt * 2 w applied once more times dt, cells at linspace nodes, g = 9.81, no torque limit).

    wellb_peer.py [--duration S] [--rpm N] [--mu MU] [--ratio R]  ->  CSV t_s,omega_top_rad_s,omega_bit_rad_s,torque_motor_nm
"""
import argparse
import math
import sys

import numpy as np


def wellb(md=2500.0, mu=0.3, ratio=0.65, o_thres=1.5):
    lc, od, idd = np.array([48.7, 114.8, 56.7, 38.88]), np.array([0.150473, 0.187322, 0.209550, 0.247280]), \
        np.array([0.096207, 0.098912, 0.071438, 0.123391])
    p = {}
    p["Ac"] = float(np.sum(lc * math.pi * ((od / 2) ** 2 - (idd / 2) ** 2)) / np.sum(lc))
    p["Jc"] = float(math.pi * np.sum(lc * math.pi * (od ** 4 - idd ** 4) / 32) / np.sum(lc))
    p["Cro"] = float(np.sum(lc * od / 2) / np.sum(lc))
    ro, ri = 0.146529 / 2, 0.123024 / 2
    p["Jp"], p["Ap"], p["Pro"] = math.pi / 2 * (ro ** 4 - ri ** 4), math.pi * (ro ** 2 - ri ** 2), ro
    p["Gp"], p["Gc"], p["rho"], p["I_TD"], p["kt"] = 61e9, 67e9, 7850.0, 2900.0, 50.0
    p["c"] = math.sqrt(p["Gp"] / p["rho"])
    p["Lc"] = 230.0
    p["Lp"] = md - p["Lc"]
    p["Pp"] = int(round(1000 * p["Lp"] / md))
    p["Pc"] = 1000 - p["Pp"]
    xp = np.linspace(0, p["Lp"], p["Pp"])
    xc = p["Lp"] + np.linspace(0, p["Lc"], p["Pc"])
    inc = lambda x: np.interp(x, [0, 500, 1600, 4000], [0, 0, 60, 60]) * math.pi / 180
    g = 9.81
    p["Pthr"] = g * np.sin(inc(xp)) * p["rho"] * p["Ap"] * p["Pro"] * mu
    p["Cthr"] = g * np.sin(inc(xc)) * p["rho"] * p["Ac"] * p["Cro"] * mu
    p["ratio"], p["o_thres"] = ratio, o_thres
    return p


class Section:
    """One section's invariants a (down-going) and b (up-going), dx, inertia per metre."""

    def __init__(self, n, length, j, thr, p):
        self.a, self.b = np.zeros(n), np.zeros(n)
        self.dx, self.rj, self.thr = length / n, j * p["rho"], thr


def rub(s, a_in, b_in, dt, p):
    """One upwind step of a section with inflows a_in (top) and b_in (bottom)."""
    c = p["c"]
    da = np.diff(np.concatenate(([a_in], s.a)))
    db = np.diff(np.concatenate((s.b, [b_in])))
    vf = dt * p["kt"] * (s.a + s.b)
    w = 0.5 * (s.a + s.b)
    stop = (s.a / dt - c / s.dx * da + s.b / dt + c / s.dx * db - 2 * vf) / 2 * s.rj
    fc = np.where(np.abs(w) < p["o_thres"], np.clip(stop, -s.thr, s.thr), np.sign(w) * s.thr * p["ratio"])
    src = vf + fc / s.rj
    s.a = s.a - dt * c / s.dx * da - dt * src
    s.b = s.b + dt * c / s.dx * db - dt * src


def run(p, duration, rpm, ctrl_dt=0.01):
    pipe = Section(p["Pp"], p["Lp"], p["Jp"], p["Pthr"], p)
    col = Section(p["Pc"], p["Lc"], p["Jc"], p["Cthr"], p)
    dt_cfl = min(pipe.dx, col.dx) / p["c"] * 0.99
    n = math.ceil(ctrl_dt / dt_cfl)
    dt = ctrl_dt / n
    z = p["Jc"] * p["Gc"] / (p["Jp"] * p["Gp"])
    w_td, w_sp, integ = 0.0, 0.0, 0.0
    w_set = rpm / 60 * 2 * math.pi
    rows = []
    for k in range(int(round(duration / ctrl_dt)) + 1):
        w_sp += (w_set - w_sp) * ctrl_dt  # their 1 s first-order setpoint filter
        u = (w_sp - w_td) * 38e3 + integ * 100e3
        integ += ctrl_dt * (w_sp - w_td)
        rows.append((k * ctrl_dt, w_td, 0.5 * (col.a[-1] + col.b[-1]), u))
        for _ in range(n):
            a0 = 2 * w_td - pipe.b[0]
            b_bit = col.a[-1]  # the bit off bottom: no torque at the end
            b_if = ((1 - z) * pipe.a[-1] + 2 * z * col.b[0]) / (1 + z)
            a_if = (2 * pipe.a[-1] - (1 - z) * col.b[0]) / (1 + z)
            rub(pipe, a0, b_if, dt, p)
            rub(col, a_if, b_bit, dt, p)
            tau_td = p["Jp"] * p["Gp"] / (2 * p["c"]) * (pipe.a[0] - pipe.b[0])
            w_td += dt / p["I_TD"] * (u - tau_td)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--rpm", type=float, default=40.0)
    ap.add_argument("--mu", type=float, default=0.3)
    ap.add_argument("--ratio", type=float, default=0.65)
    a = ap.parse_args()
    out = sys.stdout
    out.write("t_s,omega_top_rad_s,omega_bit_rad_s,torque_motor_nm\n")
    for r in run(wellb(mu=a.mu, ratio=a.ratio), a.duration, a.rpm):
        out.write("%.2f,%.9g,%.9g,%.9g\n" % r)


if __name__ == "__main__":
    main()
