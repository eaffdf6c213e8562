"""Independent SPK reader for the tests: states from Debian's python3-jplephem.

Usage: spk_jplephem.py KERNEL TDB_SECONDS...
Prints, for every segment (center, target) of the kernel and every epoch that the segment
covers, one line: target center tdb_s x y z [km] vx vy vz [km/s], numbers as repr().
"""
import sys

from jplephem.spk import SPK


def main():
    kernel = SPK.open(sys.argv[1])
    epochs = [float(a) for a in sys.argv[2:]]
    for seg in kernel.segments:
        for t in epochs:
            if not (seg.start_second <= t <= seg.end_second):
                continue
            # Two-part Julian date: J2000 plus the day fraction keeps the full precision.
            p, v = seg.compute_and_differentiate(2451545.0, t / 86400.0)
            if len(p) == 6:  # type 3: position and velocity [km/s] are both fitted
                vals = list(p)
            else:  # type 2: the velocity is the derivative, in km/day
                vals = list(p) + [x / 86400.0 for x in v]
            print(seg.target, seg.center, repr(t), " ".join(repr(float(x)) for x in vals))
    kernel.close()


if __name__ == "__main__":
    main()
