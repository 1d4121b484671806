#!/usr/bin/python3
"""Generate the decode benchmark's inputs: a large DBC (MESSAGES messages of 8 bytes, 6 or 7
signals each: Intel and Motorola, signed and unsigned, scaled, some multiplexed) and a
candump -L trace of FRAMES random frames of those messages.

usage: decode_gen.py OUT.dbc OUT.log [MESSAGES] [FRAMES] [SEED]
"""
import random
import sys


def dbc_text(rng, n_messages):
    out = ['VERSION ""', "", "NS_ :", "", "BS_:", "", "BU_: ECU TOOL", ""]
    total = 0
    for i in range(n_messages):
        ext = i % 5 == 4
        ident = (0x18F00000 + i) | 0x80000000 if ext else 0x100 + i
        out.append(f"BO_ {ident} MSG_{i:03d}: 8 ECU")
        muxed = i % 7 == 3
        n = 7 if i % 3 else 6
        bit = 0
        if muxed:
            out.append(f' SG_ MUX_{i:03d} M : 0|4@1+ (1,0) [0|15] "" TOOL')
            bit = 4
        for k in range(n - (1 if muxed else 0)):
            length = rng.choice([4, 8, 8, 10, 12, 16])
            if bit + length > 64:
                break
            motorola = (i + k) % 4 == 1
            signed = (i + k) % 3 == 0
            factor = rng.choice(["1", "0.1", "0.01", "0.5", "0.25", "2"])
            offset = rng.choice(["0", "0", "-40", "10"])
            mux = f" m{k % 3}" if muxed and k > 1 else ""
            if motorola:  # start bit = MSB in the sawtooth numbering
                msb = bit + length - 1
                pos = bit  # linear big-endian position of the MSB
                start = 8 * (pos // 8) + 7 - pos % 8
                order = "0"
                del msb
            else:
                start, order = bit, "1"
            sign = "-" if signed else "+"
            out.append(f' SG_ S{i:03d}_{k}{mux} : {start}|{length}@{order}{sign} ({factor},{offset}) [0|0] "u" TOOL')
            bit += length
            total += 1
    return "\n".join(out) + "\n", total


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    n_messages = int(sys.argv[3]) if len(sys.argv) > 3 else 330
    n_frames = int(sys.argv[4]) if len(sys.argv) > 4 else 1000000
    rng = random.Random(int(sys.argv[5]) if len(sys.argv) > 5 else 13)
    text, total = dbc_text(rng, n_messages)
    with open(sys.argv[1], "w") as f:
        f.write(text)
    ids = []
    for i in range(n_messages):
        ids.append(f"{0x18F00000 + i:08X}" if i % 5 == 4 else f"{0x100 + i:03X}")
    with open(sys.argv[2], "w") as f:
        t = 1700000000.0
        lines = []
        for n in range(n_frames):
            data = rng.getrandbits(64).to_bytes(8, "little").hex().upper()
            lines.append(f"({t + n * 1e-4:.6f}) vcan0 {ids[rng.randrange(n_messages)]}#{data}\n")
            if len(lines) >= 65536:
                f.writelines(lines)
                lines = []
        f.writelines(lines)
    print(f"{n_messages} messages, {total} signals, {n_frames} frames", file=sys.stderr)


main()
