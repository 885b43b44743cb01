"""What entering and leaving a numba parallel region costs on this host.

    python docs/bench/parallel_region.py --work 60000 --gaps 0 20000 60000 200000

A ``prange(2)`` loop of pure arithmetic (``--work`` additions per chunk, no memory traffic)
is timed 2000 times, each time after a serial loop of ``gap`` additions, on 1 and on 2
threads (fresh processes). The region's cost is the round's time less the gap's; on 2
threads, its excess over one chunk's time is the cost of starting and joining the region.
Prints one line per point; nothing is written.
"""

import argparse
import subprocess
import sys

PROBE = r"""
import sys, time
import numba, numpy as np
from numba import prange

@numba.njit(parallel=True)
def region(a, n):
    for c in prange(2):
        s = 0.0
        for i in range(n):
            s += a[c] * 1.0000001
        a[c] = s * 1e-9

@numba.njit
def serial(a, n):
    s = 0.0
    for i in range(n):
        s += a[0] * 1.0000001
    a[0] = s * 1e-9

threads, work, gap, reps = (int(v) for v in sys.argv[1:5])
numba.set_num_threads(threads)
a = np.ones(2)
region(a, 10)
serial(a, 10)

def per_call(f):
    t = time.perf_counter()
    f()
    return (time.perf_counter() - t) / reps * 1e6

def chunks():
    for _ in range(reps):
        serial(a, work)

def gaps():
    for _ in range(reps):
        serial(a, gap)

def rounds():
    for _ in range(reps):
        region(a, work)
        serial(a, gap)

chunk, pause = per_call(chunks), per_call(gaps)
total = sorted(per_call(rounds) for _ in range(3))[1]
print(f"{threads} {chunk:.1f} {pause:.1f} {total - pause:.1f}")
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=int, default=60000)
    parser.add_argument("--gaps", type=int, nargs="+", default=[0, 20000, 60000, 200000])
    parser.add_argument("--reps", type=int, default=2000)
    args = parser.parse_args()
    for gap in args.gaps:
        for threads in (1, 2):
            out = subprocess.run(
                [
                    sys.executable,
                    "-c",
                    PROBE,
                    str(threads),
                    str(args.work),
                    str(gap),
                    str(args.reps),
                ],
                check=True,
                capture_output=True,
                text=True,
            ).stdout.split()
            n, chunk, pause, region = int(out[0]), *map(float, out[1:])
            print(
                f"threads {n}: one chunk {chunk:.1f} us, serial gap {pause:.1f} us, "
                f"region {region:.1f} us (excess over one chunk {region - chunk:+.1f} us)"
            )


if __name__ == "__main__":
    main()
