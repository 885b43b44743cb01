"""The preparation calibration's table and choice (see rules/studies.smk).

Outside Snakemake: ``main(runs, study_reference, sweep, options, table, selected)``.
"""

import sys

import yaml

from rockshear.analysis.lab import read_study_reference
from rockshear.analysis.preparation import gather_rows, select_density
from rockshear.store.files import write_text_atomically
from rockshear.store.io import write_table


def main(runs, study_reference, sweep, options, table_path, selected_path, stream=sys.stderr):
    """``runs``: [(labels {dry_density, replicate}, run file)]; ``sweep``: the config's
    preparation_calibration section; ``options``: the analysis slice."""
    reference = read_study_reference(study_reference)
    lab = reference.dilation.set_index(["gradation", "normal_stress_kpa"])
    at = (sweep["gradation"], float(sweep["normal_stress_kpa"]))
    if at not in lab.index:
        raise ValueError(
            f"preparation_calibration: the laboratory gives compressions at "
            f"{sorted(set(lab.index))} only, not {at}"
        )
    analysis = options["analysis"]
    rows = gather_rows(runs, analysis["smoothing_records"], options["box_width"])
    table, choice = select_density(rows, float(lab.loc[at, "max_compression_mm"]))
    choice.update(
        gradation=sweep["gradation"],
        normal_stress_kpa=float(sweep["normal_stress_kpa"]),
        # the density was found with this method: the calibrated specimens are made with it
        method=sweep["method"],
    )
    choice["laboratory"] = reference.source
    write_table(table, table_path)
    write_text_atomically(yaml.safe_dump(choice, sort_keys=False), selected_path)
    print(table.to_string(), file=stream)
    print(f"selected: {choice['dry_density']:g} kg/m3", file=stream)
    return choice


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        list(zip(sm.params.labels, sm.input.runs, strict=True)),
        sm.input.study,
        sm.params.sweep,
        sm.params.options,
        sm.output.table,
        sm.output.selected,
    )
