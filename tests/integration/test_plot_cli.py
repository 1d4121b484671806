#!/usr/bin/python3
"""`drillhil plot` on a generated trace of 200 s (20000 frames per message, decimated to the
pixel columns): the PNG has the requested size and one panel per unit (2 units -> 2 panels,
3 -> 3, counted in the picture: the panels' black top and bottom borders), .svg writes
an SVG of the default size (1200 x 300 per panel), an unknown signal is refused (exit 2) with the closest names, and
bad options exit 2. The PNG is decoded here with zlib (no imaging library)."""
import math
import os
import struct
import subprocess
import sys
import tempfile
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hilpeer import DRILLHIL, fail  # noqa: E402

DBC = "dbc/drillstring.dbc"
tmp = os.environ.get("PLOT_TEST_DIR") or tempfile.mkdtemp()
trace = os.path.join(tmp, "t.log")
with open(trace, "w") as f:
    for k in range(20000):
        if 5000 <= k < 5020:  # a 200 ms gap in every message: > 3 cycle times
            continue
        t = 100 + k * 0.01
        bit = int(200 * math.sin(k / 300) / 0.05) if k != 12345 else 1000 * 20  # one spike of 1000 rpm
        td_speed = int(110 / 0.01)
        td_torque = int((20000 + 5000 * math.sin(k / 100)) / 0.001)
        f.write(f"({t:.6f}) vcan0 201#{struct.pack('<hhI', bit, 0, 0).hex().upper()}\n")
        f.write(f"({t:.6f}) vcan0 181#{struct.pack('<BBhi', 0, 0, td_speed, td_torque).hex().upper()}\n")
        f.write(f"({t:.6f}) vcan0 202#{struct.pack('<Q', 60000).hex().upper()}\n")


def plot(*args):
    p = subprocess.run([DRILLHIL, "plot", "--dbc", DBC, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def png_rows(path):
    """(width, height, rows of (r, g, b) bytes) of an 8-bit RGB/RGBA non-interlaced PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path} is not a PNG")
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = ihdr
    if depth != 8 or ctype not in (2, 6) or interlace:
        fail(f"unexpected PNG format {ihdr}")
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        ft = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if ft == 1:
                line[x] = (line[x] + a) & 0xFF
            elif ft == 2:
                line[x] = (line[x] + b) & 0xFF
            elif ft == 3:
                line[x] = (line[x] + (a + b) // 2) & 0xFF
            elif ft == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(bytes(line))
        prev = line
    return w, h, [bytes(r[i] for i in range(len(r)) if i % bpp < 3) for r in rows]


def panels(path, want_w, want_h):
    w, h, rows = png_rows(path)
    if (w, h) != (want_w, want_h):
        fail(f"{path}: {w}x{h}, asked for {want_w}x{want_h}")
    # a panel's top and bottom borders are black rows across more than half the width
    border = [sum(1 for x in range(w) if max(r[3 * x:3 * x + 3]) < 80) > w // 2 for r in rows]
    runs = sum(1 for y in range(h) if border[y] and (y == 0 or not border[y - 1]))
    if runs % 2:
        fail(f"{path}: {runs} border lines, not pairs")
    return runs // 2


png = os.path.join(tmp, "two.png")
rc, out, err = plot("--signals", "BIT_Speed,TD_FB.TD_Speed,TD_Torque", "--out", png, "--size", "500x400", trace)
if rc != 0:
    fail(f"plot exit {rc}: {err}")
n = panels(png, 500, 400)
if n != 2 or "3 signals in 2 panels" not in out:
    fail(f"rpm + N.m: {n} panels in the picture, stdout {out!r}")
png3 = os.path.join(tmp, "three.png")
# a window far from the start: its samples must land in it (gnuplot refuses a panel whose
# points all lie outside the x range)
rc, out, err = plot("--signals", "BIT_Speed,TD_Torque,BIT_WOB", "--out", png3, "--from", "150", "--to", "190",
                    "--size", "400x450", trace)
if rc != 0:
    fail(f"plot (3 units) exit {rc}: {err}")
n3 = panels(png3, 400, 450)
if n3 != 3:
    fail(f"rpm + N.m + N: {n3} panels")
svg = os.path.join(tmp, "p.svg")
rc, out, err = plot("--signals", "BIT_Speed", "--out", svg, trace)
head = open(svg).read(4096)
if rc != 0 or "<svg" not in head or 'width="1200"' not in head or 'height="300"' not in head:
    fail(f"svg (default size 1200 x 300 per panel): exit {rc} {err} {head[:400]!r}")

rc, out, err = plot("--signals", "BIT_Sped", "--out", os.path.join(tmp, "x.png"), trace)
if rc != 2 or "unknown signal 'BIT_Sped'; closest: BIT_STATE.BIT_Speed" not in err:
    fail(f"unknown signal: exit {rc}, stderr {err!r}")
if os.path.exists(os.path.join(tmp, "x.png")):
    fail("a picture was written for an unknown signal")
rc, out, err = plot("--signals", "NOPE.TD_Speed", trace)
if rc != 2 or "closest: TD_FB.TD_Speed" not in err:
    fail(f"unknown message: exit {rc}, stderr {err!r}")
for args, what in ((["--signals", "BIT_Speed", "--out", "x.jpg"], "--out"), (["--signals", "BIT_Speed", "--size", "9x9"], "--size"),
                   (["--signals", "BIT_Speed", "--from", "5", "--to", "2"], "--to"), ([trace], "--signals")):
    rc, out, err = plot(*args)
    if rc != 2 or what not in err:
        fail(f"plot {args}: exit {rc}, stderr {err!r}")
rc, out, err = subprocess.run([DRILLHIL, "plot", "--help"], capture_output=True, text=True).returncode, "", ""
if rc != 0:
    fail("--help")
print("PASS plot: 500x400 PNG with 2 panels (rpm, N.m), 400x450 with 3, SVG of the default size, unknown names refused")
