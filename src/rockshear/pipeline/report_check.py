"""Do the results on disk belong to this config? Checked when the report is made.

``snakemake --report`` renders whatever is in ``results/`` with the config it was given; if
the results were made with another config (another ``--configfile``, or a config edited
since), the report would describe one campaign and show another. This compares the gathered
datasets with the config: their labels (gradations, stresses, replicates, stiffnesses) and
the config slice their runs were made with (the ``config`` attribute).
"""

import json
from pathlib import Path

from . import stages


def _labels(runs):
    """{dim: sorted labels} of stages.campaign_runs / calibration_runs."""
    dims = {}
    for labels, _ in runs:
        for dim, value in labels.items():
            dims.setdefault(dim, set()).add(value)
    return {dim: sorted(values) for dim, values in dims.items()}


def _normalised(value):
    return json.loads(json.dumps(value, sort_keys=True))


def dataset_mismatches(config, root="."):
    """Sentences saying where results/datasets/*.nc disagree with ``config`` ([] if nowhere,
    or if no dataset exists yet)."""
    root = Path(root)
    checks = (
        (stages.CAMPAIGN_DATASET, stages.campaign_runs(config)),
        (stages.CALIBRATION_DATASET, stages.calibration_runs(config)),
    )
    found = []
    for path, runs in checks:
        path = root / path
        if not path.exists():
            continue
        import xarray as xr  # only when there is something to read: parsing stays fast

        with xr.open_dataset(path) as ds:
            for dim, expected in _labels(runs).items():
                on_disk = sorted(v.item() for v in ds[dim].values) if dim in ds.coords else []
                if [str(v) for v in on_disk] != [str(v) for v in expected]:
                    found.append(f"{path}: {dim} {on_disk} on disk, {expected} in the config")
            stored = ds.attrs.get("config")
        if stored is not None:
            try:
                made_with = json.loads(stored)
            except json.JSONDecodeError:
                made_with = None
            if made_with != _normalised(stages.shear_slice(config)):
                found.append(
                    f"{path}: its runs were made with other test, contact or engine settings "
                    "than the config gives"
                )
    return found


def report_warning(config, root="."):
    """One paragraph for the report ('' when the results match the config)."""
    found = dataset_mismatches(config, root)
    if not found:
        return ""
    return (
        "The results on disk do not match this report's config (rerun the workflow with "
        "this config, or make the report with the config the results came from): "
        + "; ".join(found)
        + "."
    )
