#!/usr/bin/python3
"""pycan_emu.py - the emulator loop as a user would script it with python-can and NumPy: the
peer of pycan_ratio (make bench, docs/performance.md).

    /usr/bin/python3 tests/bench/pycan_emu.py IFACE

Lockstep, like `drillhil run --clock lockstep --preset seed-lab`: each TD_CMD is checked (E2E
CRC and alive counter, from the catalog's definition), its torque (TORQUE mode) advances the
seed2dof plant (seed2dof_np.py, NumPy) one 10 ms period, and the answer goes out in
drillhil's order: TD_FB (E2E protected), TD_POS, BIT_STATE, AXIAL_STATE, and EMU_STATUS every
10th period. Layouts by hand with struct, as dbc/drillstring.dbc gives them. Runs until a
signal ends it.
"""
import math
import os
import struct
import sys

import can

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from seed2dof_np import C, K, Seed2dof  # noqa: E402

TD_CMD, TD_FB, TD_POS, BIT_STATE, AXIAL_STATE, EMU_STATUS = 0x101, 0x181, 0x182, 0x201, 0x202, 0x301
RPM = 30.0 / math.pi


def crc_table():
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return table


CRC_TABLE = crc_table()


def e2e_crc(can_id, data):
    """CRC-8/SAE-J1850 over ID low byte, ID high byte, data[1..7]."""
    crc = 0xFF
    for byte in bytes((can_id & 0xFF, can_id >> 8)) + bytes(data[1:8]):
        crc = CRC_TABLE[crc ^ byte]
    return crc ^ 0xFF


def protected(can_id, body):
    """8 bytes: the E2E CRC, then body (7 bytes)."""
    data = bytearray(b'\0' + body)
    data[0] = e2e_crc(can_id, data)
    return data


def main(argv):
    if len(argv) != 1:
        sys.stderr.write('usage: pycan_emu.py IFACE\n')
        return 2
    bus = can.Bus(interface='socketcan', channel=argv[0], can_filters=[{'can_id': TD_CMD, 'can_mask': 0x7FF}])
    plant = Seed2dof()
    last_counter, fb_counter, period = None, 0, 0
    while True:
        msg = bus.recv()
        d = msg.data
        ok = len(d) == 8 and d[0] == e2e_crc(TD_CMD, d)
        counter = d[1] & 0x0F if len(d) == 8 else None
        ok = ok and (last_counter is None or 1 <= (counter - last_counter) % 16 <= 2)
        last_counter = counter if ok else last_counter
        torque = struct.unpack_from('<i', d, 2)[0] * 0.001 if ok and (d[1] >> 4) & 3 == 1 else 0.0
        x = plant.step(torque)
        period += 1
        fb_counter = (fb_counter + 1) & 0x0F
        t_string = K * (x[0] - x[1]) + C * (x[2] - x[3])
        frames = [(TD_FB, protected(TD_FB, struct.pack('<Bhi', fb_counter | (0 if ok else 2) << 4,
                                                        round(x[2] * RPM * 100), round(t_string * 1000)))),
                  (TD_POS, struct.pack('<Ii', round((x[0] % (2 * math.pi)) * 1e6), int(x[0] // (2 * math.pi)))),
                  (BIT_STATE, struct.pack('<Q', (round(x[3] * RPM / 0.05) & 0xFFFF)
                                          | (round(t_string / 0.01) & 0x3FFFFFF) << 16)),
                  (AXIAL_STATE, struct.pack('<Q', 0))]
        if period % 10 == 0:
            frames.append((EMU_STATUS, struct.pack('<BBIBB', 2, 0, period * 10 & 0xFFFFFFFF, 0, 0)))
        for can_id, data in frames:
            bus.send(can.Message(arbitration_id=can_id, data=data, is_extended_id=False))


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
