"""The largest difference between the host's and the chip's sampled rows
(scripts/on_chip.sh): each row's values are f32 bit patterns."""

import struct
import sys


def rows(path):
    out, flight = {}, None
    for line in open(path):
        f = line.split()
        if f and f[0] == "flight":
            flight = f[1]
        elif f and f[0] == "row":
            vals = [struct.unpack("<f", struct.pack("<I", int(h, 16)))[0] for h in f[2:]]
            out[(flight, int(f[1]))] = vals
    return out


host, chip = rows(sys.argv[1]), rows(sys.argv[2])
worst = (0.0, None)
for key in sorted(set(host) & set(chip)):
    for i, (a, b) in enumerate(zip(host[key], chip[key])):
        if abs(a - b) > worst[0] or (a != b and worst[1] is None):
            worst = (abs(a - b), (key, i, a, b))
missing = sorted(set(host) ^ set(chip))
if worst[1] is None:
    print(f"no sampled value differs; rows on one side only: {missing[:5]}")
else:
    (flight, k), i, a, b = worst[1]
    print(f"largest difference {worst[0]:.3e}: {flight} row {k} value {i}: host {a!r}, chip {b!r}")
