"""Each swept stiffness against the laboratory; the chosen one (see rules/analysis.smk).

Outside Snakemake: ``main(calibration, study, curves, options, gradation, refine, runs_path,
errors_path, selected_path)``.
"""

import sys

import xarray as xr
import yaml

from rockshear.analysis.aggregate import passed_runs
from rockshear.analysis.lab import reference_for
from rockshear.analysis.strength import calibration_error, calibration_table, select_stiffness
from rockshear.store.files import write_text_atomically
from rockshear.store.io import write_table


def main(
    calibration,
    study,
    curves,
    options,
    gradation,
    refine,
    runs_path,
    errors_path,
    selected_path,
    stream=sys.stderr,
):
    """``calibration``: the calibration dataset's file; ``study``, ``curves``: the laboratory
    files (``curves`` None without measured curves); ``options``: the analysis slice;
    ``gradation``: the calibration gradation; ``refine``: interpolate between stiffnesses."""
    analysis = options["analysis"]
    reference = reference_for(study, curves, analysis, options["box_width"])
    with xr.open_dataset(calibration) as dataset:
        if analysis["exclude_failed"]:  # failed runs out of the errors and the choice
            dataset = passed_runs(dataset.load())
        runs = calibration_table(
            dataset, analysis["smoothing_records"], analysis["initial_slope_strain"]
        )
        errors = calibration_error(dataset, reference, gradation, analysis["smoothing_records"])
    choice = select_stiffness(errors, refine=refine)
    choice.update(gradation=gradation, laboratory=reference.source)
    if analysis["exclude_failed"]:
        choice["excluded_failed_runs"] = int(dataset.attrs.get("excluded_runs", 0))
    write_table(runs, runs_path)
    write_table(errors, errors_path)
    write_text_atomically(yaml.safe_dump(choice, sort_keys=False), selected_path)
    print(errors.to_string(), file=stream)
    print(f"selected: {choice['stiffness']:g} N/m ({choice['method']})", file=stream)
    return choice


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        sm.input.dataset,
        sm.input.study,
        getattr(sm.input, "curves", None),
        sm.params.options,
        sm.params.gradation,
        sm.params.refine,
        sm.output.runs,
        sm.output.errors,
        sm.output.selected,
    )
