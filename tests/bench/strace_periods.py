#!/usr/bin/python3
"""strace_periods.py [--skip-policy] LOG [SKIP] - system calls per realtime period, from `strace -f -o LOG drillhil run
--clock realtime` (bench_guest.sh, calls_per_period of make bench).

The realtime loop sleeps once per wake-up (clock_nanosleep TIMER_ABSTIME), reads the frames that
came in until the socket has none (a recvmsg failing with EAGAIN), then runs its period: one send
call with the period's frames. Under strace every call costs 1 ms or more in the user-mode-linux
guest, so the loop falls behind, and a late wake-up reads the frames that queued meanwhile and
runs the missed periods at once (loop.overrun catch-up: one send each). A total divided by the
periods would count those cheap periods and depend on the load. So the calls of each wake-up
(from one clock_nanosleep up to the next; the first SKIP wake-ups, the start, and the last one
left out; also those that stopped reading before the socket was empty, at the loop's cap of
frames per wake-up) are fitted as
    calls = fixed + per_frame x (frames received: a recvmsg each, or a recvmmsg's count)
                  + per_late x (send calls - 1: the periods caught up)
and calls_per_period is fixed + per_frame: an on-time period that receives the one TD_CMD the
drive sends per period. The loop's calls are the same every period, so the fit is exact
(residual 0) when the model holds; a residual says that it does not. Prints
    calls_per_period=X wakeups=N on_time=K frames_per_wakeup=M fixed=F per_frame=P per_late=Q
    residual=R [NAME=MEAN ...]
where on_time counts the wake-ups with one period and NAME=MEAN is the mean count of each call
over those.
--skip-policy: the run had loop.overrun=skip (bench_guest.sh's fallback on a loaded machine: a
loop that strace holds back further than a period per wake-up never catches up, and catch-up's
wake-ups then all stop at the frame cap). Each wake-up then runs one period, and the policy itself
reads the clock once after the period's work (src/sim/clock.c clk_work_done), which catch-up, the
default, does not: the calls after the send are counted (after_send=A) and left out of
calls_per_period. calls_per_period=n/a, with the reason on stderr, when fewer than 3 wake-ups were
usable or they do not determine that figure (e.g. every one with the same number of frames).
"""
import re
import sys

import numpy as np

SENDS = {'sendmmsg', 'sendmsg', 'sendto', 'write'}
CALL = re.compile(r'^\s*(?:\d+\s+)?(?:[\d.:]+\s+)?(?:<\.\.\. (\w+) resumed>|(\w+)\()')
RET = re.compile(r'= (-?\d+)(?: E\w+)?(?: \(.*\))?\s*$')
VLEN = re.compile(r'\], (\d+), MSG_')


def calls(path):
    """(name, failed, frames, empty) of each system call in the log, in order; a call split by
    strace into '<unfinished ...>' and '<... resumed>' counts once (at its start). frames: what a
    receive returned (recvmsg: 1, recvmmsg: its count); empty: the receive read the socket empty
    (a recvmsg failing with EAGAIN, a recvmmsg returning fewer than it asked for)."""
    out = []
    with open(path, errors='replace') as f:
        for line in f:
            m = CALL.match(line)
            if not m or m.group(1):
                continue
            name, failed = m.group(2), ' = -1 E' in line
            r, v = RET.search(line), VLEN.search(line)
            ret = int(r.group(1)) if r else 0
            frames = (1 if name == 'recvmsg' else max(ret, 0)) if name in ('recvmsg', 'recvmmsg') and not failed else 0
            empty = (name == 'recvmsg' and failed) or (name == 'recvmmsg' and (failed or (v and ret < int(v.group(1)))))
            out.append((name, failed, frames, bool(empty)))
    return out


def wakeups(seq):
    """The wake-ups that read the socket empty: lists of (name, failed) from one clock_nanosleep
    up to the next."""
    cut = [i for i, c in enumerate(seq) if c[0] == 'clock_nanosleep']
    wake = [seq[a:b] for a, b in zip(cut, cut[1:])]
    return [w for w in wake if any(c[3] for c in w)]


def na(why):
    sys.stderr.write('strace_periods.py: %s\n' % why)
    print('calls_per_period=n/a')
    return 0


def after_send(w):
    """The calls of a wake-up after its last send call."""
    last = max((i for i, c in enumerate(w) if c[0] in SENDS), default=len(w) - 1)
    return len(w) - 1 - last


def main(argv):
    skip_policy = bool(argv) and argv[0] == '--skip-policy'
    argv = argv[1:] if skip_policy else argv
    if len(argv) not in (1, 2) or (len(argv) == 2 and not argv[1].isdigit()):
        sys.stderr.write('usage: strace_periods.py [--skip-policy] LOG [SKIP]\n')
        return 2
    skip = int(argv[1]) if len(argv) == 2 else 1
    try:
        wake = wakeups(calls(argv[0]))[skip:]
    except OSError as e:
        return na('%s: %s' % (argv[0], e.strerror))
    if len(wake) < 3:
        return na('%s: %d usable wake-ups after the first %d, too few' % (argv[0], len(wake), skip))
    x = np.array([(1.0, sum(c[2] for c in w), sum(c[0] in SENDS for c in w) - 1.0) for w in wake])
    y = np.array([float(len(w)) for w in wake])
    coef = np.linalg.lstsq(x, y, rcond=None)[0]
    want = np.array([1.0, 1.0, 0.0])  # on time, one frame
    if not np.allclose(want @ np.linalg.pinv(x) @ x, want, atol=1e-2):  # rank-deficient x: pinv to ~1e-3
        return na('%s: the %d wake-ups do not determine an on-time period with one frame (frames %s, '
                  'sends %s)' % (argv[0], len(wake), sorted(set(x[:, 1].astype(int))), sorted(set(x[:, 2].astype(int) + 1))))
    residual = float(np.sqrt(np.mean((x @ coef - y) ** 2)))
    tail = float(np.mean([after_send(w) for w in wake])) if skip_policy else 0.0
    on_time = [w for w, late in zip(wake, x[:, 2]) if late == 0]
    names = sorted({c[0] for w in on_time for c in w})
    mean = ' '.join('%s=%.2f' % (k, sum(c[0] == k for w in on_time for c in w) / len(on_time)) for k in names)
    print('calls_per_period=%.2f wakeups=%d on_time=%d frames_per_wakeup=%.2f fixed=%.2f per_frame=%.2f per_late=%.2f '
          'residual=%.2f%s %s' % (float(want @ coef) - tail, len(wake), len(on_time), float(np.mean(x[:, 1])), coef[0],
                                  coef[1], coef[2], residual, ' after_send=%.2f' % tail if skip_policy else '', mean))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
