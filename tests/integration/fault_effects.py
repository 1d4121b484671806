#!/usr/bin/python3
"""Each stock fault scenario's effect, looked for in what `drillhil test --out DIR` wrote
(DIR/fault-NAME/trace.log: candump -L stamped with simulated time; trace.csv).

    fault_effects.py DIR NAME...     exit 0 when every NAME's effect is there, else 1 and why

Used by tests/integration/test_test_faults*.sh (docs/testing.md, "The fault catalogue")."""
import csv
import os
import sys

FB, POS, BIT, CMD = 0x181, 0x182, 0x201, 0x101
OUT = sys.argv[1] if len(sys.argv) > 1 else "."


def frames(name):
    rows = []
    for line in open(os.path.join(OUT, "fault-" + name, "trace.log")):
        t, _, frame = line.split()
        ident, data = frame.split("#", 1)
        rows.append((float(t[1:-1]), int(ident, 16), bytes.fromhex(data), len(ident) == 8))
    return rows


def sent(rows, ident, t0, t1):
    return [r for r in rows if r[1] == ident and not r[3] and t0 < r[0] < t1]


def speed(data):  # TD_FB.TD_Speed, 0.01 rpm, signed
    return int.from_bytes(data[2:4], "little", signed=True) * 0.01


def crc_ok(ident, data):  # CRC-8/SAE-J1850 over the ID (low byte first) and data 1..7 (dbc/e2e.h)
    c = 0xFF
    for b in bytes([ident & 0xFF, ident >> 8]) + data[1:8]:
        c ^= b
        for _ in range(8):
            c = ((c << 1) ^ 0x1D) & 0xFF if c & 0x80 else (c << 1) & 0xFF
    return (c ^ 0xFF) == data[0]


def col(name, c, t0, t1):
    rows = csv.DictReader(open(os.path.join(OUT, "fault-" + name, "trace.csv")))
    return [float(x[c]) for x in rows if t0 < float(x["t_s"]) < t1]


def drop():
    r = frames("drop")
    assert len(sent(r, FB, 3.0, 4.0)) < 0.97 * len(sent(r, POS, 3.0, 4.0)), "no TD_FB missing"
    assert len(sent(r, FB, 4.0, 6.01)) == len(sent(r, POS, 4.0, 6.01)), "TD_FB missing after"


def corrupt():
    r = frames("corrupt")
    wrong = [i for i, x in enumerate(sent(r, FB, 3.0, 6.01)) if not crc_ok(FB, x[2])]
    assert wrong == list(range(20)), f"bad CRCs at {wrong[:25]}"
    assert all(crc_ok(FB, x[2]) for x in sent(r, FB, 0.0, 3.0)), "a bad CRC before"


def delay():
    r = frames("delay")
    assert not sent(r, FB, 3.0, 3.045), "TD_FB in the first 5 periods"
    assert sent(r, FB, 3.05, 3.2), "no late TD_FB"


def duplicate():
    r = frames("duplicate")
    fb = sent(r, FB, 3.0, 4.0)
    dups = sum(1 for a, b in zip(fb, fb[1:]) if a[2] == b[2] and a[0] == b[0])
    assert dups > 20, f"{dups} repeats"
    fb = sent(r, FB, 4.0, 6.01)
    assert not any(a[2] == b[2] and a[0] == b[0] for a, b in zip(fb, fb[1:])), "repeats after the fault"


def reorder():
    fb = sent(frames("reorder"), FB, 3.0, 3.6)
    back = sum(1 for a, b in zip(fb, fb[1:]) if (b[2][1] & 15) == ((a[2][1] & 15) - 1) % 16)
    assert back >= 1, "no TD_FB out of order"


def error_frames():
    err = [x for x in frames("error-frames") if x[3] and x[1] & 0x20000000]
    assert len(err) == 50 and all(3.0 < x[0] < 3.51 for x in err), f"{len(err)} error frames"


def bus_off():
    r = frames("bus-off")
    assert not [x for x in r if x[1] != CMD and 3.0 < x[0] < 3.29], "the emulator sent"
    assert sent(r, FB, 3.3, 3.4) and sent(r, CMD, 3.0, 3.29), "not back, or the controller silent"


def sensor_dropout():
    r = frames("sensor-dropout")
    assert not sent(r, BIT, 3.0, 3.99) and sent(r, BIT, 2.9, 3.0) and sent(r, BIT, 4.0, 4.1), "BIT_STATE"
    assert len(sent(r, POS, 3.0, 3.99)) > 90, "other frames missing"


def encoder_frozen():
    r = frames("encoder-frozen")
    assert len({speed(x[2]) for x in sent(r, FB, 3.005, 3.49)}) == 1, "the speed moved"
    assert len({speed(x[2]) for x in sent(r, FB, 3.6, 4.0)}) > 5, "still frozen"


def encoder_noise():
    r = frames("encoder-noise")
    steps = [abs(speed(b[2]) - speed(a[2])) for fb in [sent(r, FB, 3.005, 5.0)] for a, b in zip(fb, fb[1:])]
    calm = [abs(speed(b[2]) - speed(a[2])) for fb in [sent(r, FB, 5.05, 6.01)] for a, b in zip(fb, fb[1:])]
    assert sum(steps) / len(steps) > 3 * sum(calm) / len(calm), "no noise on the speed"


def encoder_loss():
    r = frames("encoder-loss")
    st = [(x[2][1] >> 4, speed(x[2])) for x in sent(r, FB, 3.005, 3.49)]
    assert st and all(s == (4, 0.0) for s in st), "not ENCODER_FAULT with speed 0"
    assert all(x[2][1] >> 4 == 0 for x in sent(r, FB, 3.6, 6.01)), "status after"


def torque_limit():
    assert max(abs(v) for v in col("torque-limit", "torque_motor_nm", 3.005, 4.5)) <= 8000, "beyond the limit"
    assert max(abs(v) for v in col("torque-limit", "torque_motor_nm", 0, 3.0)) > 8000, "never above"


def derate():
    assert max(abs(v) for v in col("derate", "torque_motor_nm", 4.0, 4.5)) <= 6000, "beyond the derated limit"


def vfd_trip():
    assert max(col("vfd-trip", "torque_motor_nm", 3.005, 3.5)) == 0.0, "torque during the trip"
    assert max(col("vfd-trip", "torque_motor_nm", 3.6, 6.0)) > 1000, "no torque after"


def mean(v):
    return sum(v) / len(v)


def formation():  # the bit's friction x 1.4: its torque follows
    before, after = mean(col("formation", "torque_bit_nm", 2.5, 3.0)), mean(col("formation", "torque_bit_nm", 4.5, 6.0))
    assert after > 1.3 * before, f"bit torque {before:.0f} -> {after:.0f} N.m"


def bit_stuck():
    assert max(col("bit-stuck", "bit_rpm", 3.2, 4.0)) < 1.0, "the bit turned"


def pack_off():
    assert mean(col("pack-off", "torque_motor_nm", 3.5, 6.0)) > 24000, "no torque added"


def twist_off():
    assert max(col("twist-off", "bit_rpm", 5.0, 6.0)) < 1.0, "the bit turns"


# CANopen (protocol = cia402, node 1): the node's heartbeat, EMCY, TPDO1; the master's RPDO1, SDO
HB, EMCY, TPDO1, RPDO1, SDO_RX = 0x701, 0x081, 0x181, 0x201, 0x601


def emcy_codes(rows, t0, t1):
    return [(r[0], int.from_bytes(r[2][0:2], "little"), r[2][2]) for r in sent(rows, EMCY, t0, t1)]


def canopen_heartbeat_stop():
    r = frames("canopen-heartbeat-stop")
    beats = [x[0] for x in sent(r, HB, 0.0, 6.01) if x[2] == b"\x05"]
    assert [t for t in beats if 3.0 < t < 5.0] == [], "a heartbeat while stopped"
    assert any(t < 3.0 for t in beats) and any(t > 5.0 for t in beats), "no heartbeat before or after"
    assert len(sent(r, TPDO1, 3.0, 5.0)) >= 199, "the PDOs stopped too"


def canopen_rpdo_loss():
    r = frames("canopen-rpdo-loss")
    assert len(sent(r, RPDO1, 3.0, 3.5)) >= 49, "the master stopped sending: the loss is the node's"
    codes = emcy_codes(r, 3.0, 3.5)
    assert codes and codes[0][1] == 0x8250 and codes[0][2] & 0x10, f"no RPDO timeout EMCY: {codes}"
    assert 3.05 < codes[0][0] < 3.2, f"the EMCY at {codes[0][0]}, not after the 100 ms deadline"
    assert max(col("canopen-rpdo-loss", "torque_motor_nm", 3.2, 3.5)) == 0.0, "torque while in FAULT"


def canopen_emcy():
    r = frames("canopen-emcy")
    codes = emcy_codes(r, 2.99, 6.01)
    assert codes and codes[0][1] == 0x4310 and codes[0][2] == 0x09, f"not 0x4310 with temperature: {codes}"
    assert [c for c in codes[1:2] if c[1] == 0] != [], f"no 'no error' EMCY after the reset: {codes}"
    assert emcy_codes(r, 0.0, 2.99) == [], "an EMCY before"


def canopen_node_reset():
    r = frames("canopen-node-reset")
    boots = [x[0] for x in sent(r, HB, -1.0, 6.01) if x[2] == b"\x00"]
    assert len(boots) == 2 and abs(boots[1] - 3.0) < 1e-9, f"boot-ups at {boots}"
    assert len(sent(r, SDO_RX, 2.99, 3.02)) >= 5, "the master did not configure the node again"
    assert min(col("canopen-node-reset", "top_rpm", 5.5, 6.0)) > 45, "not back"


def main():
    bad = 0
    for name in sys.argv[2:]:
        try:
            globals()[name.replace("-", "_")]()
        except (AssertionError, OSError, ValueError, ZeroDivisionError) as e:
            print(f"{name}: {e}")
            bad += 1
    print(f"effects: {len(sys.argv) - 2 - bad} of {len(sys.argv) - 2} seen ({' '.join(sys.argv[2:])})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
