"""Command line: `rockshear bench` (more subcommands come with the test protocol)."""

import argparse
import sys


def _positive_int(text):
    value = int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def build_parser():
    parser = argparse.ArgumentParser(prog="rockshear", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    bench = sub.add_parser("bench", help="time the DEM engine on a dense shear-box packing")
    bench.add_argument("--particles", choices=("clumps", "spheres"), default="clumps")
    bench.add_argument("--steps", type=_positive_int, default=20000, help="timed steps")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument(
        "--parents", type=_positive_int, default=700, help="number of particles (default 700)"
    )
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.command == "bench":
        from .bench import main as bench_main

        bench_main(args.particles, args.steps, args.json, args.parents)
    return 0


if __name__ == "__main__":
    sys.exit(main())
