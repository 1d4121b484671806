#!/usr/bin/python3
"""Torque and drag in the deviated well (issue 25 item 2): `drillhil batch --preset wellb-drilling-rgd`
on the hook (hook.mode = speed: the block at a constant speed, the bit 100 m off bottom, a 1000 kg
lumped BHA as rgd-wave-hook's) against a soft-string torque-and-drag computation written here
(Johancsik et al. 1984, integrated from the bit up on its own 0.1 m elements):
    dT/ds = w cos(inc) - mu N v / |c|,  dM/ds = mu N r (r omega) / |c|,  c = (v, r omega),
    N = sqrt((T dazi sin(inc))^2 + (w sin(inc) - T dinc)^2) per metre (string.side_force weight+tension),
T from the BHA's buoyed weight along the hole at the bit, v the axial speed down (pick-up < 0).
Well B's survey (vertical to 500 m, built to 60 deg at 1600 m, tangent), its collar and pipe, in air
and in 1200 kg/m^3 mud, mu 0.3 (static = kinetic, so the stiction band does not matter):
  - rotating at 40 rpm off bottom, the block held: hook load and surface torque (the model's string
    torque at the top minus its sections' viscous damping, sum damping L omega) within 1 %;
  - pick-up and slack-off at 0.1 m/s without rotation: the hook load within 1 %;
  - tripping (string.side_force weight: the side force does not depend on the tension): the torque
    while picking up at 0.2 m/s and turning, against the torque turning with the block held times
    r omega / sqrt(v^2 + (r omega)^2) of each section (their shares from the computation here),
    within 2 %; the drag is the pick-up's reduced likewise (hook load above the rotating one).
Means over 40-120 s of 120 s (the string's axial and torsional waves ring: Coulomb friction at a
steady sliding speed does not damp them). Needs no bus."""
import csv
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

BUILD = os.environ.get("BUILD", "build")
G = 9.80665
RHO = 7850.0
# wells.c, well_b_published: the collar (230 m at the bit) and the pipe to 2500 m
PIPE_A = math.pi / 4.0 * (0.146529 ** 2 - 0.123024 ** 2)
PIPE_R = 0.146529 / 2.0
COLLAR_A, COLLAR_R, COLLAR_TOP = 0.022866, 0.09713, 2270.0
DEPTH = 2500.0
DAMPING = ((2270.0, 0.014895), (230.0, 0.30790))  # (length, N.m.s/rad/m): pipe, collar
BHA_MASS = 1000.0
MU = 0.3
RPM = 40.0
DURATION, T_FROM = 120.0, 40.0


def inclination(md):
    """Well B's survey 0:0, 500:0, 1600:60, 4000:60: a constant build in one plane."""
    return np.radians(np.clip((md - 500.0) / 1100.0, 0.0, 1.0) * 60.0)


def soft_string(mud, v, omega, tension=True, ds=0.1):
    """Hook load [N] and surface torque per section [N.m] (pipe, collar) of the soft string."""
    n = int(round(DEPTH / ds))
    md = (np.arange(n) + 0.5) * ds
    inc = inclination(md)
    build = np.where((md > 500.0) & (md < 1600.0), math.radians(60.0) / 1100.0, 0.0)
    t = BHA_MASS * G * (1.0 - mud / RHO) * math.cos(inclination(DEPTH))
    torque = [0.0, 0.0]
    for k in range(n - 1, -1, -1):
        collar = md[k] > COLLAR_TOP
        area, r = (COLLAR_A, COLLAR_R) if collar else (PIPE_A, PIPE_R)
        w = (RHO - mud) * area * G
        c = math.hypot(v, r * omega)
        axial, turning = (-v / c, r * omega / c) if c > 0.0 else (0.0, 0.0)
        sin_i, cos_i = math.sin(inc[k]), math.cos(inc[k])

        def side(tm):
            return abs(w * sin_i - tm * build[k]) if tension else abs(w * sin_i)

        tm = t + 0.5 * w * cos_i * ds
        for _ in range(4):  # the element's middle tension with its own drag (fixed point)
            tm = t + 0.5 * (w * cos_i + MU * side(tm) * axial) * ds
        n_mid = side(tm)
        t += (w * cos_i + MU * n_mid * axial) * ds
        torque[1 if collar else 0] += MU * n_mid * r * turning * ds
    return t, torque


def column(header, name):
    """The column whose name is `name` or starts with it (a unit suffix)."""
    for i, h in enumerate(header):
        if h == name or h.startswith(name + "_"):
            return i
    sys.exit("FAIL: no column %s in %s" % (name, header))


def model(work, tag, mud, block_speed, rpm, side_force="weight+tension"):
    """Mean hook load, string torque and top speed over T_FROM..DURATION."""
    path = os.path.join(work, tag + ".csv")
    sets = ["hook.mode=speed", "hook.block_speed=%g" % block_speed, "hook.height=100",
            "plant.bha_mass=%g" % BHA_MASS, "well.mud_density=%g" % mud, "string.side_force=" + side_force,
            "string.mu_static=%g" % MU, "string.mu_kinetic=%g" % MU, "drive.speed_rpm=%g" % rpm]
    cmd = [os.path.join(BUILD, "drillhil"), "batch", "--preset", "wellb-drilling-rgd", "--duration",
           str(DURATION), "--csv", path]
    for s in sets:
        cmd += ["--set", s]
    run = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if run.returncode != 0:
        sys.exit("FAIL: %s exited %d: %s" % (" ".join(cmd), run.returncode, run.stderr.strip()))
    with open(path) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    sel = data[data[:, column(header, "t")] >= T_FROM]
    return tuple(float(sel[:, column(header, c)].mean()) for c in ("hook_load", "torque_string", "omega_top"))


failures = []


def check(what, got, want, tol):
    err = got / want - 1.0
    print("%-44s model %12.1f  soft string %12.1f  %+.3f %%" % (what, got, want, 100.0 * err))
    if not abs(err) <= tol:
        failures.append("%s: %.6g against %.6g (%+.2f %%, allowed %.0f %%)" % (what, got, want, 100 * err, 100 * tol))


omega = RPM * 2.0 * math.pi / 60.0
with tempfile.TemporaryDirectory() as work:
    for mud in (0.0, 1200.0):
        where = "air" if mud == 0.0 else "mud %g" % mud
        hook, torque, w_top = model(work, "rot%g" % mud, mud, 0.0, RPM)
        want_hook, want_m = soft_string(mud, 0.0, w_top)
        damping = sum(length * c for length, c in DAMPING) * w_top
        check("%s rotating: hook load N" % where, hook, want_hook, 0.01)
        check("%s rotating: surface torque N.m" % where, torque - damping, sum(want_m), 0.01)
        for v, name in ((-0.1, "pick-up"), (0.1, "slack-off")):
            hook, _, _ = model(work, "%s%g" % (name, mud), mud, v, 0.0)
            check("%s %s %g m/s: hook load N" % (where, name, abs(v)), hook, soft_string(mud, v, 0.0)[0], 0.01)

    # tripping: the torque reduction while picking up and turning
    v = -0.2
    hook_r, torque_r, w_r = model(work, "trip-rot", 0.0, 0.0, RPM, "weight")
    hook_t, torque_t, w_t = model(work, "trip-up", 0.0, v, RPM, "weight")
    _, m_rot = soft_string(0.0, 0.0, w_r, tension=False)
    _, m_trip = soft_string(0.0, v, w_r, tension=False)
    ratio = sum(m_trip) / sum(m_rot)
    damp = sum(length * c for length, c in DAMPING)
    friction_r, friction_t = torque_r - damp * w_r, torque_t - damp * w_t
    print("tripping at %g m/s and %.3f rad/s: torque x %.4f (pipe r omega / |c| %.4f, collar %.4f)" %
          (v, w_r, ratio, PIPE_R * w_r / math.hypot(v, PIPE_R * w_r), COLLAR_R * w_r / math.hypot(v, COLLAR_R * w_r)))
    check("tripping torque N.m", friction_t, friction_r * ratio, 0.02)
    check("tripping hook load N", hook_t, soft_string(0.0, v, w_r, tension=False)[0], 0.01)
    if not hook_t > hook_r:
        failures.append("picking up while turning: hook load %.6g not above the rotating %.6g" % (hook_t, hook_r))

if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("ok")
