"""rockshear: numerical direct-shear campaigns on crushed rock (DEM).

rockshear specimen --config CONFIG.yaml --gradation A --seed 1 -o SPECIMEN.nc
rockshear shear --config CONFIG.yaml SPECIMEN.nc --normal-stress-kpa 100 --stiffness 1e8 -o RUN.nc
rockshear bench [--particles clumps|spheres] [--parents N] [--threads N] [--repeat N]
                [--order cell|placement] [--json]
rockshear export-vtk RUN.nc [-o OUT_DIR]
rockshear makespan BENCHMARK_DIR [--cores N ...] [--nodes K ...] [--cores-per-node C]
rockshear workflow [SNAKEMAKE ARGS]   (checks the config files, then runs snakemake)

Progress goes to stderr through the "rockshear" logger: -q shows only warnings, -v adds
debug messages.
"""

import argparse
import logging
import math
import sys

from . import __version__
from .dem.engine import SimulationError
from .errors import OutputError, QualityError


def _positive_int(text):
    value = int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value


def build_parser():
    parser = argparse.ArgumentParser(
        prog="rockshear", description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    parser.add_argument(
        "--version", action="version", version=f"%(prog)s {__version__}", help="print the version"
    )
    verbosity = parser.add_mutually_exclusive_group()
    verbosity.add_argument(
        "-v", "--verbose", action="store_true", help="more progress output (debug messages)"
    )
    verbosity.add_argument(
        "-q", "--quiet", action="store_true", help="no progress output, only warnings and errors"
    )
    sub = parser.add_subparsers(dest="command", required=True)

    specimen = sub.add_parser("specimen", help="generate a specimen (clumps in the shear box)")
    specimen.add_argument("--config", help="workflow config YAML (default: built-in defaults)")
    specimen.add_argument("--gradation", required=True, help="gradation name, e.g. A")
    specimen.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    specimen.add_argument("-o", "--output", required=True, help="specimen netCDF file")
    specimen.add_argument("--overwrite", action="store_true", help="replace an existing output")

    shear = sub.add_parser("shear", help="consolidate and shear a specimen")
    shear.add_argument("specimen", help="specimen netCDF file")
    shear.add_argument("--config", help="workflow config YAML (default: built-in defaults)")
    shear.add_argument(
        "--normal-stress-kpa",
        type=_positive_float,
        required=True,
        help="target normal stress held by the servo during shearing, kPa",
    )
    shear.add_argument(
        "--stiffness", type=_positive_float, default=None, help="particle kn = ks, N/m"
    )
    shear.add_argument("-o", "--output", required=True, help="run netCDF file")
    shear.add_argument("--overwrite", action="store_true", help="replace an existing output")
    shear.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    shear.add_argument(
        "--strict",
        action="store_true",
        help="exit with an error when the run fails a quality gate (test.strict_quality)",
    )

    bench = sub.add_parser("bench", help="time the DEM engine on a dense shear-box packing")
    bench.add_argument(
        "--particles",
        choices=("clumps", "spheres"),
        default="clumps",
        help="clumped particles or single spheres (default clumps)",
    )
    bench.add_argument("--steps", type=_positive_int, default=20000, help="timed steps")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument(
        "--parents", type=_positive_int, default=700, help="number of particles (default 700)"
    )
    bench.add_argument(
        "--repeat",
        type=_positive_int,
        default=1,
        help="time the steps N times from the same state, report the median (default 1)",
    )
    bench.add_argument(
        "--order",
        choices=("cell", "placement"),
        default="cell",
        help="bodies renumbered by cell, as specimens are, or left in placement order "
        "(default cell)",
    )
    for command in (specimen, shear, bench):
        command.add_argument(
            "--threads",
            type=_positive_int,
            help="threads (same results for any count; default engine.threads, bench 1)",
        )
    export = sub.add_parser("export-vtk", help="write a run's snapshots as a ParaView series")
    export.add_argument("run", help="run netCDF file")
    export.add_argument("-o", "--output", help="output folder (default: RUN_vtk next to RUN)")
    sub.add_parser(
        "workflow",
        help="check the config files (line and column of a YAML error), then run snakemake "
        "with the same arguments",
        add_help=False,
    )
    makespan = sub.add_parser(
        "makespan", help="wall time of a finished campaign on N cores or a cluster"
    )
    makespan.add_argument("benchmarks", help="the campaign's benchmarks/ folder")
    makespan.add_argument(
        "--cores", type=_positive_int, nargs="+", help="core counts (default 1, 2, 4, ...)"
    )
    makespan.add_argument(
        "--nodes", type=_positive_int, nargs="+", help="cluster sizes (default 1, 2, 4, 8)"
    )
    makespan.add_argument("--cores-per-node", type=_positive_int, help="cores per node (default 2)")
    makespan.add_argument(
        "--job-overhead-s",
        type=float,
        help="per-job overhead on the cluster: submission, queue, start (default 30 s)",
    )
    makespan.add_argument(
        "--config", help="the campaign's config YAML (the calibration gradation; default C)"
    )
    makespan.add_argument(
        "--threads-per-job", type=_positive_int, default=1, help="threads per job"
    )
    makespan.add_argument(
        "--parallel-efficiency",
        type=_positive_float,
        help="e of the speed-up 1 + (T - 1) e with T threads (default 0.7, measured on a "
        "gradation-A run)",
    )
    return parser


def _run(args):
    if args.command == "workflow":
        from .pipeline.launch import run_workflow

        return run_workflow(args.snakemake_args)
    if args.command == "bench":
        from .bench.benchmark import main as bench_main

        bench_main(
            args.particles,
            args.steps,
            args.json,
            args.parents,
            args.repeat,
            args.threads or 1,
            args.order,
        )
        return 0
    if args.command == "export-vtk":
        from pathlib import Path

        from .export.vtk import export_vtk

        run = Path(args.run)
        out_dir = Path(args.output or run.with_name(f"{run.stem}_vtk"))
        written = export_vtk(run, out_dir)
        print(f"wrote {len(written)} files to {out_dir}")
        return 0
    if args.command == "makespan":
        from .pipeline.config import load_config
        from .pipeline.makespan import main as makespan_main

        if args.job_overhead_s is not None and args.job_overhead_s < 0:
            raise ValueError(f"--job-overhead-s: must be >= 0, got {args.job_overhead_s}")
        given = {  # the options left out take makespan.py's defaults
            "cores_per_node": args.cores_per_node,
            "overhead": args.job_overhead_s,
            "efficiency": args.parallel_efficiency,
        }
        makespan_main(
            args.benchmarks,
            args.cores,
            args.nodes,
            config=load_config(args.config) if args.config else None,
            threads=args.threads_per_job,
            **{name: value for name, value in given.items() if value is not None},
        )
        return 0
    from .pipeline.config import check_box_fits, load_config

    config = load_config(args.config)
    if args.threads:
        config["engine"]["threads"] = args.threads
    if args.command == "specimen":
        from .runs import make_specimen

        if args.gradation not in config["gradations"]:
            raise ValueError(
                f"--gradation: unknown {args.gradation!r}; allowed: {sorted(config['gradations'])}"
            )
        check_box_fits(config, args.gradation, "--gradation")
        make_specimen(config, args.gradation, args.seed, args.output, overwrite=args.overwrite)
    elif args.command == "shear":
        from .runs import run_direct_shear

        stiffness = args.stiffness or config["contact"]["stiffness"]
        run_direct_shear(
            config,
            args.specimen,
            args.normal_stress_kpa,
            stiffness,
            args.output,
            args.resume,
            strict=args.strict,
            overwrite=args.overwrite,
        )
    return 0


class _StderrHandler(logging.StreamHandler):
    """Writes to the sys.stderr of the moment (a test's capture, a redirected stream)."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):
        pass


_HANDLER = _StderrHandler()
_HANDLER.setFormatter(logging.Formatter("%(message)s"))


def configure_logging(verbose=False, quiet=False):
    """The "rockshear" logger for the command line: plain lines on stderr, INFO by default,
    DEBUG with -v, WARNING with -q. Library users configure logging themselves."""
    logger = logging.getLogger("rockshear")
    if _HANDLER not in logger.handlers:
        logger.addHandler(_HANDLER)
    logger.setLevel(logging.DEBUG if verbose else logging.WARNING if quiet else logging.INFO)
    return logger


def main(argv=None):
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if args.command == "workflow":
        args.snakemake_args = extra  # every argument after "workflow" is Snakemake's
    elif extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    configure_logging(args.verbose, args.quiet)
    try:
        return _run(args)
    except (ValueError, FileNotFoundError, OutputError) as error:
        if args.debug:
            raise
        # bad input: one line naming the option, no traceback
        print(f"rockshear {args.command}: error: {error}", file=sys.stderr)
        return 2
    except QualityError as error:
        print(f"rockshear {args.command}: quality gate failed: {error}", file=sys.stderr)
        return 3
    except SimulationError as error:
        print(f"rockshear {args.command}: simulation failed: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
    except Exception as error:  # anything else: one line, the traceback with --debug
        if args.debug:
            raise
        print(
            f"rockshear {args.command}: error: {type(error).__name__}: {error} "
            "(--debug shows the traceback)",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
