#!/usr/bin/python3
"""seed2dof_np.py - the seed2dof scheme in NumPy: the peer of numpy_ratio (make bench).

    /usr/bin/python3 tests/bench/seed2dof_np.py STEPS      (BUILD selects the drillhil build)

The model of src/plant/seed2dof.c with the seed-lab parameters: two inertias, a spring and a
damper, viscous + Coulomb friction (sgn) at both ends, work and dissipation integrated with
the motion; classic RK4 at h = 0.01 s with a constant motor torque of 1.2 N.m (as
bench_plant.c runs it). As a user would write it: the right-hand side vectorised over the two
bodies with NumPy arrays, the RK4 stages and the time steps a Python loop (each step needs the
one before: nothing to vectorise across time). Prints
    numpy_seed2dof steps=N cpu_s=.. steps_per_s=.. max_rel_err=..
where max_rel_err compares the state after STEPS steps with `drillhil batch` run on the same
model (the same scheme, so a scheme error shows as far more than rounding).
Also the plant of the python-can peer (pycan_emu.py): Seed2dof.step().
"""
import os
import subprocess
import sys
import time

import numpy as np

# seed-lab (drillhil config): j_top, j_bit, k, c, c_top, c_bit, t_coulomb_top, t_coulomb_bit
J = np.array([0.518, 0.0318])
K, C = 0.073, 0.0001
C_VISC = np.array([0.18, 0.03])
T_COUL = np.array([0.7, 0.4])
SIDE = np.array([-1.0, 1.0])  # the string torque acts against the top and on the bit
H = 0.01
TORQUE = 1.2


class Seed2dof:
    """State [phi_top, phi_bit, w_top, w_bit, work_in, dissipated]; step(tm) advances h."""

    def __init__(self, h=H):
        self.x = np.zeros(6)
        self.h = h

    @staticmethod
    def rhs(x, tm):
        w = x[2:4]
        ts = K * (x[0] - x[1]) + C * (x[2] - x[3])
        fric = C_VISC * w + T_COUL * np.sign(w)
        acc = (SIDE * ts - fric + np.array([tm, 0.0])) / J
        dw = x[2] - x[3]
        return np.concatenate((w, acc, (tm * x[2], C * dw * dw + fric @ w)))

    def step(self, tm):
        x, h = self.x, self.h
        k1 = self.rhs(x, tm)
        k2 = self.rhs(x + h / 2 * k1, tm)
        k3 = self.rhs(x + h / 2 * k2, tm)
        k4 = self.rhs(x + h * k3, tm)
        self.x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return self.x


def drillhil_state(steps):
    """phi_top_rad, phi_bit_rad, omega_top_rad_s, omega_bit_rad_s after steps steps of drillhil batch (it runs duration/h + 1)."""
    drillhil = os.path.join(os.environ.get('BUILD', 'build'), 'drillhil')
    out = subprocess.run([drillhil, 'batch', '--preset', 'seed-lab', '--set', 'drive.source=torque',
                          '--set', 'drive.torque=%g' % TORQUE, '--duration', '%.2f' % ((steps - 1) * H), '--csv', '-'],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    head = out[0].split(',')
    last = dict(zip(head, map(float, out[-1].split(','))))
    return np.array([last['phi_top_rad'], last['phi_bit_rad'], last['omega_top_rad_s'], last['omega_bit_rad_s']])


def main(argv):
    if len(argv) != 1 or not argv[0].isdigit() or int(argv[0]) < 1:
        sys.stderr.write('usage: seed2dof_np.py STEPS\n')
        return 2
    steps = int(argv[0])
    m = Seed2dof()
    c0 = time.process_time()
    for _ in range(steps):
        m.step(TORQUE)
    cpu = time.process_time() - c0
    ref = drillhil_state(steps)
    err = float(np.max(np.abs(m.x[:4] - ref) / np.maximum(np.abs(ref), 1e-12)))
    print('numpy_seed2dof steps=%d cpu_s=%.3f steps_per_s=%.4g max_rel_err=%.1e' % (steps, cpu, steps / cpu, err))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
