#!/usr/bin/python3
"""bus_load.py - the share of a CAN bus the catalog's cyclic frames take (make bench).

    /usr/bin/python3 tests/bench/bus_load.py [DBC] [BITRATE]    (dbc/drillstring.dbc, 500000)

Reads the DBC with canmatrix (independent of drillhil's parser). A classic data frame with s
data bytes has g + 8 s bits that bit stuffing applies to (g = 34 for an 11-bit ID: SOF, ID,
RTR, IDE, r0, DLC, CRC; 54 for a 29-bit one) and 13 that it does not (CRC delimiter, ACK slot
and delimiter, 7 EOF, 3 intermission). The worst case inserts one stuff bit per 4 bits after
the first (Davis, Burns, Bril, Lukkien, "CAN schedulability analysis: refuted, revisited and
revised", Real-Time Systems 35, 2007, eq. 2):
    bits(s) = g + 8 s + 13 + floor((g + 8 s - 1) / 4)        (135 for s = 8, 11-bit ID)
load = sum over messages with a GenMsgCycleTime of bits / cycle time, over the bit rate.
Messages without a cycle time (EMU_CTRL: on demand) are listed and not counted.
Prints a line per message, then: bus_load_pct=X
"""
import os
import sys

import canmatrix.formats


def frame_bits(dlc, extended):
    g = 54 if extended else 34
    return g + 8 * dlc + 13 + (g + 8 * dlc - 1) // 4


def main(argv):
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')
    path = argv[0] if argv else os.path.join(root, 'dbc', 'drillstring.dbc')
    bitrate = float(argv[1]) if len(argv) > 1 else 500e3
    db = next(iter(canmatrix.formats.loadp(path).values()))
    total = 0.0
    for f in sorted(db.frames, key=lambda f: f.arbitration_id.id):
        cycle_ms = int(f.attributes.get('GenMsgCycleTime', 0) or 0)
        bits = frame_bits(f.size, f.arbitration_id.extended)
        rate = bits * 1000.0 / cycle_ms if cycle_ms > 0 else 0.0
        total += rate
        print('  %-12s 0x%03x  %d bytes  %3d bits  %s' % (
            f.name, f.arbitration_id.id, f.size, bits,
            '%4d ms  %7.0f bit/s' % (cycle_ms, rate) if cycle_ms > 0 else 'on demand (not counted)'))
    print('  total %.0f bit/s of %.0f bit/s' % (total, bitrate))
    print('bus_load_pct=%.2f' % (100.0 * total / bitrate))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
