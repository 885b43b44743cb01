"""Where a shear run's memory goes: resident memory after each stage of one run, in a fresh
process, in the order the workflow's job does them.

    python docs/bench/run_memory.py SPECIMEN.nc --strain 0.003 --repeat 3

The stages: the interpreter, numpy, snakemake's script preamble (every job of the workflow
imports it), numba, numba's first dispatch (a trivial cached function: numba builds its
typing and target contexts and touches LLVM on first use), netCDF4 (which reads and writes
the files; a run loads neither xarray nor pandas, and the last row says whether either was
loaded), rockshear's run module, the specimen read, the test built (the kernels of placement and
neighbour search loaded from numba's cache), the consolidation and the shearing (the step
kernels), and the run file written. Each stage's figure is the process's resident set
(``VmRSS``) with its anonymous and file-backed parts (``RssAnon``, ``RssFile``: the latter are
pages of shared libraries, LLVM's above all, which concurrent jobs share), and the peak
(``VmHWM``). Each kernel that numba loads from its cache is listed with the memory its
loading added.

A first untimed process fills numba's cache. Rows are medians over ``--repeat`` processes and
go to docs/bench/run_memory.csv with the git commit of the code that ran.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from rockshear.bench.records import append_rows
from rockshear.store.provenance import git_commit

HERE = Path(__file__).resolve().parent
CSV = HERE / "run_memory.csv"
FIELDS = [
    "git_commit",
    "specimen",
    "strain",
    "stage",
    "rss_mb",
    "anon_mb",
    "file_mb",
    "peak_mb",
    "repeats",
]

PROBE = r"""
import json, sys
stages = []
def memory():
    d = {}
    for line in open("/proc/self/status"):
        key, _, value = line.partition(":")
        if key in ("VmRSS", "RssAnon", "RssFile", "VmHWM"):
            d[key] = int(value.split()[0]) / 1024
    return d
def stage(name):
    stages.append((name, memory()))
specimen_path, strain, work = sys.argv[1], float(sys.argv[2]), sys.argv[3]
stage("interpreter")
import numpy
stage("numpy")
import snakemake.script
stage("snakemake.script")
import numba
stage("numba imported")
sys.path.insert(0, work)
import trivial
trivial.add(1, 2)
stage("numba's first dispatch")
import netCDF4
stage("netCDF4")
import numba.core.caching as caching
loads = []
load_overload = caching.Cache.load_overload
def recorded(self, sig, target_context):
    before = memory()["VmRSS"]
    result = load_overload(self, sig, target_context)
    loads.append((self._name.split(" ")[1], memory()["VmRSS"] - before))
    return result
caching.Cache.load_overload = recorded
from rockshear import runs
from rockshear.dem.cache import prepare_kernels
from rockshear.pipeline import stages as pipeline_stages
from rockshear.pipeline.config import validate
from rockshear.protocol.direct_shear import DirectShearTest
from rockshear.store import io
stage("rockshear.runs")
prepare_kernels()
config = validate({"test": {"max_shear_strain": strain}})
specimen = io.read_specimen(specimen_path)
stage("specimen read")
test = DirectShearTest(specimen, config, 200e3, 1e8)
stage("test built (placement kernels)")
class Quiet:
    def update(self, *args): pass
    def say(self, *args, **kwargs): pass
    def warn(self, *args): pass
test.consolidate(Quiet())
stage("consolidated (step kernels)")
test.shear(Quiet(), checkpoint=None)
stage("sheared")
dataset = io.run_dataset(test, specimen_path, pipeline_stages.shear_slice(config), runs.RECORDED)
io.write_file(dataset, work + "/run.nc")
stage("run file written")
heavy = [name for name in ("xarray", "pandas") if name in sys.modules]
stage("loaded: " + (", ".join(heavy) or "neither xarray nor pandas"))
print(json.dumps({"stages": stages, "loads": loads}))
"""

TRIVIAL = "import numba\n\n@numba.njit(cache=True)\ndef add(a, b):\n    return a + b\n"


def probe(specimen, strain, work):
    out = subprocess.run(
        [sys.executable, "-c", PROBE, str(specimen), str(strain), work],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("specimen", type=Path)
    parser.add_argument("--strain", type=float, default=0.003)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        Path(work, "trivial.py").write_text(TRIVIAL)
        probe(args.specimen, args.strain, work)  # fills the caches
        results = [probe(args.specimen, args.strain, work) for _ in range(args.repeat)]
    names = [name for name, _ in results[0]["stages"]]
    commit = git_commit()
    rows = []
    for i, name in enumerate(names):
        m = [r["stages"][i][1] for r in results]
        rows.append(
            dict(
                git_commit=commit,
                specimen="/".join(args.specimen.parts[-2:]),
                strain=args.strain,
                stage=name,
                rss_mb=round(statistics.median(x["VmRSS"] for x in m), 1),
                anon_mb=round(statistics.median(x["RssAnon"] for x in m), 1),
                file_mb=round(statistics.median(x["RssFile"] for x in m), 1),
                peak_mb=round(statistics.median(x["VmHWM"] for x in m), 1),
                repeats=len(results),
            )
        )
    kernels = {}
    for r in results:
        for name, added in r["loads"]:
            kernels.setdefault(name, []).append(added)
    for name, added in kernels.items():
        rows.append(
            dict(
                git_commit=commit,
                specimen="/".join(args.specimen.parts[-2:]),
                strain=args.strain,
                stage=f"kernel loaded: {name}",
                rss_mb=round(statistics.median(added), 1),
                repeats=len(added),
            )
        )
    append_rows(CSV, FIELDS, rows)
    width = max(len(r["stage"]) for r in rows)
    for r in rows:
        line = f"{r['stage']:<{width}}  {r['rss_mb']:7.1f} MB"
        if "anon_mb" in r:
            line += f"  (anon {r['anon_mb']:.1f}, file {r['file_mb']:.1f}, peak {r['peak_mb']:.1f})"
        print(line)


if __name__ == "__main__":
    main()
