"""Snakemake wrapper: each swept stiffness against the laboratory; the chosen one."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import xarray as xr  # noqa: E402
import yaml  # noqa: E402

from rockshear.analysis.lab import reference_for  # noqa: E402
from rockshear.analysis.strength import calibration_error, calibration_table, select_stiffness  # noqa: E402
from rockshear.store.files import write_text_atomically  # noqa: E402
from rockshear.store.io import write_table  # noqa: E402

sm = snakemake  # noqa: F821
options = sm.params.options["analysis"]
reference = reference_for(
    sm.input.study,
    getattr(sm.input, "curves", None),
    sm.params.options["analysis"],
    sm.params.options["box_width"],
)
with xr.open_dataset(sm.input.dataset) as calibration:
    runs = calibration_table(
        calibration, options["smoothing_records"], options["initial_slope_strain"]
    )
    errors = calibration_error(
        calibration, reference, sm.params.gradation, options["smoothing_records"]
    )
choice = select_stiffness(errors, refine=sm.params.refine)
choice.update(gradation=sm.params.gradation, laboratory=reference.source)
write_table(runs, sm.output.runs)
write_table(errors, sm.output.errors)
write_text_atomically(yaml.safe_dump(choice, sort_keys=False), sm.output.selected)
print(errors.to_string(), file=sys.stderr)
print(f"selected: {choice['stiffness']:g} N/m ({choice['method']})", file=sys.stderr)
