#!/usr/bin/python3
"""report.py OUTDIR - the table and the final line of make bench, from run-bench.sh's raw outputs
(plant.txt, wave10k.txt, numpy.txt, busload.txt, guest.txt, decode.txt, octave.txt in OUTDIR). A figure that
could not be measured is n/a (the packages that were missing, OUTDIR/missing.txt, are repeated on stderr);
targets are reported (met / MISSED), never enforced (exit 0)."""
import os
import re
import sys


def read(out, name):
    try:
        with open(os.path.join(out, name)) as f:
            return f.read()
    except OSError:
        return ''


def fields(text, prefix):
    """key=value pairs of the last line starting with prefix, as floats where they parse."""
    line = [ln for ln in text.splitlines() if ln.startswith(prefix)]
    kv = dict(re.findall(r'(\w+)=([^\s]+)', line[-1][len(prefix):])) if line else {}
    return {k: float(v) if re.fullmatch(r'[-+0-9.eE]+', v) else v for k, v in kv.items()}


def ratio(a, b):
    return a / b if isinstance(a, float) and isinstance(b, float) and b > 0 else None


def fmt(v, spec):
    return 'n/a' if v is None else spec % v


def number(kv, key):
    """kv[key] as a float when it is a plain number, else None (n/a, absent)."""
    v = kv.get(key, '')
    return float(v) if re.fullmatch(r'[0-9.]+', v) else None


def main(out):
    plant = read(out, 'plant.txt').splitlines()
    guest = read(out, 'guest.txt')
    seed = next((ln for ln in plant if ln.startswith('seed-lab')), '')
    m = re.search(r'([0-9.e+]+) steps/s', seed)
    seed_rate = float(m.group(1)) if m else None
    wave10k = read(out, 'wave10k.txt')
    w = dict(re.findall(r'(\w+)=([0-9.]+)', wave10k))
    m = re.search(r'([0-9.e+]+)x real time', wave10k)
    wave_rt = float(m.group(1)) if m else None
    npy = fields(read(out, 'numpy.txt'), 'numpy_seed2dof')
    ct10, dh10 = fields(guest, 'ct_10ms:'), fields(guest, 'dh_10ms:')
    ct1, dh1 = fields(guest, 'ct_1ms:'), fields(guest, 'dh_1ms:')
    echo, dh, py = fields(guest, 'resp_echo:'), fields(guest, 'resp_drillhil:'), fields(guest, 'resp_pycan:')
    gkv = dict(re.findall(r'^(\w+)=(\S+)$', guest, re.M))
    period = fields(guest, 'period_calls:')
    octave = read(out, 'octave.txt')
    okv = dict(re.findall(r'^(\w+)=(\S+)$', octave, re.M))
    dh_seed, oct_seed = fields(octave, 'drillhil_seed_lab'), fields(octave, 'octave_seed2dof')
    dec = re.findall(r'^decode_ratio=(\S+)$', read(out, 'decode.txt'), re.M)
    bus = re.findall(r'^bus_load_pct=(\S+)$', read(out, 'busload.txt'), re.M)
    figures = {
        'loop_p99_ratio': ratio(dh10.get('p99'), ct10.get('p99')),
        'response_ratio': ratio(dh.get('p99_us'), echo.get('p99_us')),
        'pycan_ratio': ratio(py.get('p99_us'), dh.get('p99_us')),
        'numpy_ratio': ratio(seed_rate, npy.get('steps_per_s')),
        'wave10k_rt': wave_rt,
        'rss_kib': float(gkv['rss_kib']) if re.fullmatch(r'\d+', gkv.get('rss_kib', '')) else None,
        'loop_allocs': float(gkv['loop_allocs']) if re.fullmatch(r'\d+', gkv.get('loop_allocs', '')) else None,
        'bus_load_pct': float(bus[-1]) if bus else None,
        'decode_ratio': float(dec[-1]) if dec and re.fullmatch(r'[0-9.]+', dec[-1]) else None,
        'calls_per_cmd': number(gkv, 'calls_per_cmd'),
        'calls_per_period': number(gkv, 'calls_per_period'),
        'loop1ms_p99_ratio': ratio(dh1.get('p99'), ct1.get('p99')),
        'overruns_1ms': dh1.get('overruns') if isinstance(dh1.get('overruns'), float) else None,
        'octave_ratio': number(okv, 'octave_ratio'),
    }
    targets = {'loop_p99_ratio': ('<=', 1.2), 'response_ratio': ('<=', 1.3), 'pycan_ratio': ('>=', 3.0),
               'numpy_ratio': ('>=', 300.0), 'wave10k_rt': ('>=', 25.0), 'rss_kib': ('<', 8192.0),
               'loop_allocs': ('<=', 0.0), 'decode_ratio': ('>=', 30.0),
               'calls_per_cmd': ('<=', 2.5), 'calls_per_period': ('<=', 4.0), 'loop1ms_p99_ratio': ('<=', 1.3),
               'octave_ratio': ('>=', 2000.0)}

    def lat(d, key):
        return '%s/%s/%s/%s' % tuple(fmt(d.get(k), '%.0f') for k in key)

    us = ('min', 'p50', 'p99', 'max')
    ps = ('min_us', 'p50_us', 'p99_us', 'max_us')
    print('\n| figure | drillhil | reference | value | target |')
    print('|---|---|---|---|---|')
    rows = [
        ('loop_p99_ratio', 'wake-up us min/p50/p99/max at 10 ms: %s, overruns %s' % (lat(dh10, us), fmt(dh10.get('overruns'), '%.0f')),
         'cyclictest: %s' % lat(ct10, us)),
        ('loop1ms_p99_ratio', 'wake-up us min/p50/p99/max at 1 ms: %s, %s wake-ups' % (lat(dh1, us), fmt(dh1.get('n'), '%.0f')),
         'cyclictest -i 1000: %s' % lat(ct1, us)),
        ('overruns_1ms', 'periods overrun in the %s s at 1 ms' % os.environ.get('BENCH_LOOP_S', '30'), '-'),
        ('response_ratio', 'TD_CMD->TD_FB us min/p50/p99/max: %s (n=%s, bad %s)' % (lat(dh, ps), fmt(dh.get('n'), '%.0f'), fmt(dh.get('bad_fb'), '%.0f')),
         'C echo: %s' % lat(echo, ps)),
        ('pycan_ratio', 'as above', 'python-can + NumPy: %s (bad %s)' % (lat(py, ps), fmt(py.get('bad_fb'), '%.0f'))),
        ('numpy_ratio', 'seed2dof %s steps/s' % fmt(seed_rate, '%.3g'),
         'NumPy %s steps/s (rel. err %s)' % (fmt(npy.get('steps_per_s'), '%.3g'), fmt(npy.get('max_rel_err'), '%.0e'))),
        ('wave10k_rt', 'wave, 10 km, %s cells, 1 ms' % w.get('cells', '?'), 'real time'),
        ('rss_kib', 'peak RSS, %s s realtime run with drive-fw' % os.environ.get('BENCH_FOOT_S', '60'), '8 MiB'),
        ('loop_allocs', 'malloc/calloc/realloc between the first and last deadline', '0'),
        ('bus_load_pct', 'default catalog at its cycle times, worst-case stuffing', '500 kbit/s'),
        ('decode_ratio', 'drillhil decode --csv frames/s', 'canmatrix'),
        ('calls_per_cmd', 'system calls per lockstep command (strace -c -f, 300 - 100 commands)', 'the C echo: 2'),
        ('calls_per_period', 'system calls per on-time realtime period at 10 ms with drive-fw: %s + %s per frame received '
         '(%s wake-ups, overrun=%s%s)' % (fmt(period.get('fixed'), '%.2f'), fmt(period.get('per_frame'), '%.2f'),
                                          fmt(period.get('wakeups'), '%.0f'), period.get('overrun', 'n/a'),
                                          ', less %s after the send' % fmt(period.get('after_send'), '%.2f')
                                          if 'after_send' in period else ''),
         'issue 26: a sleep, the receives, one sendmmsg'),
        ('octave_ratio', 'seed-lab whole process %s steps/s (CPU); the plain-C floor of the scheme (seed_floor.c) '
         'would give %s' % (fmt(dh_seed.get('steps_per_s'), '%.3g'), okv.get('floor_ratio', 'n/a')),
         'the seed\'s scheme in Octave %s steps/s (rel. err %s)' % (fmt(oct_seed.get('steps_per_s'), '%.3g'),
                                                            fmt(oct_seed.get('max_rel_err'), '%.0e'))),
    ]
    for name, mine, ref in rows:
        v = figures.get(name)
        t = targets.get(name)
        verdict = '-'
        if t and v is not None:
            ok = {'<=': v <= t[1], '>=': v >= t[1], '<': v < t[1]}[t[0]]
            verdict = '%s %g: %s' % (t[0], t[1], 'met' if ok else 'MISSED')
        elif t:
            verdict = '%s %g: n/a' % t
        print('| %s | %s | %s | %s | %s |' % (name, mine, ref, fmt(v, '%.4g'), verdict))
    spec = {'rss_kib': '%.0f', 'loop_allocs': '%.0f', 'bus_load_pct': '%.2f', 'calls_per_cmd': '%.2f',
            'calls_per_period': '%.2f', 'overruns_1ms': '%.0f', 'octave_ratio': '%.0f'}
    sys.stdout.flush()
    sys.stderr.write(read(out, 'missing.txt'))
    print('bench: ' + ' '.join('%s=%s' % (k, fmt(v, spec.get(k, '%.3g'))) for k, v in figures.items()))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else 'build/bench/last'))
