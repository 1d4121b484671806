#!/usr/bin/python3
"""The configuration sweep of issue 28 item 3 as a test: every key of `drillhil config` x every
preset x the hostile values {0, -1, 1e-300, 1e300, nan, inf, -inf, 2^64+1, '', a subnormal, the
ends of the key's range} (and each name of a choice key), each as one short `drillhil batch
--set KEY=VALUE --csv FILE` run. For every run:

  - no signal (a crash), an exit status of 0, 1 or 2, and a message on stderr when not 0;
  - no NaN or inf in the CSV it wrote (complete or not) nor in the summary line;
  - exit 0 only with a state that has not diverged: every speed in the CSV within the plant's
    physical bound (PLANT_OMEGA_LIMIT, 1e4 rad/s);
  - and within RUN_TIMEOUT_S: a run that takes longer is reported (not a crash, but a
    configuration no bound refuses).

The keys a batch run parses but does not read ([loop], [iomap], [canopen]: the bus's) give the
same answer on every preset, so they run on the first preset only. Runs on the host, two at a time;
about 2 minutes on the development machine (SWEEP_KEYS=a,b limits it to some keys, SWEEP_PRESETS
to some presets).
"""
import concurrent.futures
import math
import os
import re
import subprocess
import sys
import tempfile

BUILD = os.environ.get("BUILD", "build")
DRILLHIL = os.path.join(BUILD, "drillhil")
DURATION = "0.05"  # 50 steps at 1 ms, 5 at 10 ms: a divergence of the explicit schemes shows at once
RUN_TIMEOUT_S = 60
OMEGA_LIMIT = 1e4
BUS_ONLY = ("loop.", "iomap.", "canopen.")
HOSTILE = ["0", "-1", "1e-300", "1e300", "nan", "inf", "-inf", "18446744073709551617", "", "0x1p-1074"]
NUMBER_RE = re.compile(r"^([a-z0-9_.*]+)\s+(number|integer|choice|text|bool)\s+(.*)$")
RANGE_RE = re.compile(r"[\[(]\s*(\S+),\s*(\S+)\]")


def keys_and_presets():
    """(key, kind, extra values) from `drillhil config`, and the preset names."""
    out = subprocess.run([DRILLHIL, "config"], capture_output=True, text=True, check=True).stdout
    keys = []
    for line in out.splitlines():
        m = NUMBER_RE.match(line)
        if not m:
            continue
        key, kind, rest = m.groups()
        extra = []
        r = RANGE_RE.search(rest)
        if kind in ("number", "integer") and r:
            extra = [r.group(1), r.group(2)]
        elif kind == "choice":
            extra = rest.split()[0].split("|")
        keys.append((key.replace("*", "pipe"), kind, extra))
    presets = [line.split()[0] for line in
               subprocess.run([DRILLHIL, "presets"], capture_output=True, text=True, check=True).stdout.splitlines()
               if line.strip()]
    return keys, presets


def not_finite(text):
    return re.search(r"(?i)\b-?(nan|inf)\b", text) is not None


def csv_speeds_beyond(path):
    """The first speed in the CSV beyond the bound (columns omega_top_rad_s, omega_bit_rad_s), or None."""
    try:
        with open(path) as f:
            header = f.readline().strip().split(",")
            cols = [header.index(c) for c in ("omega_top_rad_s", "omega_bit_rad_s") if c in header]
            for line in f:
                fields = line.split(",")
                for c in cols:
                    v = float(fields[c])
                    if not math.isfinite(v) or abs(v) > OMEGA_LIMIT:
                        return v
    except (OSError, ValueError, IndexError):
        return None
    return None


def run_one(job, work):
    preset, key, value = job
    csv = os.path.join(work, "%d.csv" % (hash(job) & 0xFFFFFFFF))
    argv = [DRILLHIL, "batch", "--preset", preset, "--set", "%s=%s" % (key, value), "--duration", DURATION,
            "--csv", csv]
    where = "batch --preset %s --set '%s=%s'" % (preset, key, value)
    try:
        p = subprocess.run(argv, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return "slow", "%s: still running after %d s" % (where, RUN_TIMEOUT_S)
    problems = []
    if p.returncode < 0:
        problems.append("killed by signal %d" % -p.returncode)
    elif p.returncode not in (0, 1, 2):
        problems.append("exit %d" % p.returncode)
    elif p.returncode != 0 and not p.stderr.strip():
        problems.append("exit %d without a message" % p.returncode)
    csv_text = ""
    if os.path.exists(csv):
        with open(csv, errors="replace") as f:
            csv_text = f.read()
    if not_finite(csv_text):
        problems.append("NaN/inf in the CSV")
    if p.returncode == 0:
        if not_finite(p.stderr):
            problems.append("exit 0 with NaN/inf in the summary: " + p.stderr.strip()[-200:])
        beyond = csv_speeds_beyond(csv)
        if beyond is not None:
            problems.append("exit 0 with a diverged speed %g rad/s" % beyond)
    if os.path.exists(csv):
        os.unlink(csv)
    return ("fail", "%s: %s (stderr: %s)" % (where, "; ".join(problems), p.stderr.strip()[-300:])) if problems \
        else ("ok", str(p.returncode))


def main():
    keys, presets = keys_and_presets()
    only_keys = os.environ.get("SWEEP_KEYS")
    only_presets = os.environ.get("SWEEP_PRESETS")
    if only_keys:
        keys = [k for k in keys if k[0] in only_keys.split(",")]
    if only_presets:
        presets = [p for p in presets if p in only_presets.split(",")]
    jobs = []
    for i, preset in enumerate(presets):
        for key, _, extra in keys:
            if i == 0 or not key.startswith(BUS_ONLY):
                jobs += [(preset, key, v) for v in dict.fromkeys(HOSTILE + extra)]
    counts = {"ok": 0, "fail": 0, "slow": 0}
    status = {"0": 0, "1": 0, "2": 0}
    failures = []
    with tempfile.TemporaryDirectory(prefix="test_config_sweep.") as work:
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            for kind, what in pool.map(lambda j: run_one(j, work), jobs):
                counts[kind] += 1
                if kind == "ok":
                    status[what] += 1
                else:
                    failures.append(what)
    for f in failures[:40]:
        print("FAIL: " + f)
    print("%d runs (%d keys x %d presets): %d ok (exit 0: %d, 1: %d, 2: %d), %d failed, %d slow" %
          (len(jobs), len(keys), len(presets), counts["ok"], status["0"], status["1"], status["2"], counts["fail"],
           counts["slow"]))
    ok = counts["fail"] == 0 and counts["slow"] == 0 and len(jobs) > 0
    print("PASS test_config_sweep" if ok else "FAIL test_config_sweep")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
