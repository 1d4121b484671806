#!/usr/bin/python3
"""bit_hf.py - the bit's high-frequency oscillation while slipping (docs/model.md, "Assumptions").

    /usr/bin/python3 tests/bench/bit_hf.py [SET ...]     e.g.  plant.j_bit=60

Runs `drillhil batch` (BUILD, default build) for field-wave and field-lumped at 40 rpm / 100 kN,
250 rpm / 100 kN and 110 rpm / 120 kN with the given --set values, and prints per run the SSI and
stuck share of the summary line and `hf`: the RMS [rad/s] of the bit speed minus its 51 ms moving
average over the slipping samples (bit speed > 1 rad/s, not stuck) of the last 20 s.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np


def hf_rms(csv):
    d = np.genfromtxt(csv, delimiter=',', names=True)
    m = d['t_s'] > d['t_s'][-1] - 20.0
    w = d['omega_bit_rad_s'][m]
    hp = w - np.convolve(w, np.ones(51) / 51.0, mode='same')
    slip = (d['stuck'][m] == 0) & (w > 1.0)
    slip[:30] = slip[-30:] = False   # the moving average's edges
    return float(np.sqrt(np.mean(hp[slip] ** 2))) if slip.any() else 0.0


def main(sets):
    drillhil = os.path.join(os.environ.get('BUILD', 'build'), 'drillhil')
    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, 'run.csv')
        for preset in ('field-wave', 'field-lumped'):
            for rpm, wob in ((40, 100e3), (250, 100e3), (110, 120e3)):
                cmd = [drillhil, 'batch', '--preset', preset, '--csv', csv,
                       '--set', 'drive.speed_rpm=%g' % rpm, '--set', 'bit.wob=%g' % wob]
                for s in sets:
                    cmd += ['--set', s]
                r = subprocess.run(cmd, capture_output=True, text=True)
                if r.returncode != 0:
                    sys.stderr.write(r.stderr)
                    return r.returncode
                summary = r.stderr.strip()
                ssi = summary.split('SSI ')[1].split(' ')[0]
                stuck = summary.split('stuck ')[1]
                print('%-12s %3d rpm %3.0f kN  SSI %s  stuck %6s  hf %.3f rad/s  %s'
                      % (preset, rpm, wob / 1e3, ssi, stuck, hf_rms(csv), ' '.join(sets)))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
