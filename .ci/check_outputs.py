"""Assert that a finished campaign folder holds every figure, table and the report."""

import sys
from pathlib import Path

import pandas as pd

root = Path(sys.argv[1]) / "results"
figures = sorted((root / "figures").glob("fig*.png"))
names = {p.stem.split("_")[0] for p in figures}
expected = {f"fig{n:02d}" for n in (3, 4, 5, 6, 7, 8, 10, 11, 12, 13, 14, 15)}
assert names == expected, f"figures: missing {sorted(expected - names)}"
for png in figures:
    assert png.with_suffix(".pdf").stat().st_size > 0, png
    assert png.stat().st_size > 10_000, f"{png} looks empty"
for table in ("strength", "envelope_fits", "dilation", "findings", "calibration_error"):
    frame = pd.read_csv(root / "tables" / f"{table}.csv")
    assert len(frame) > 0, table
assert (root / "calibration" / "selected.yaml").exists()
assert (root / "report.html").stat().st_size > 100_000, "report.html"
assert list((root / "vtk").rglob("*.pvd")), "no VTK series"
print(f"{len(figures)} figures, tables, selected stiffness, VTK and the report are there")
