"""Power-law envelopes (DEM and laboratory) and bootstrap bands (see rules/analysis.smk).

Outside Snakemake: ``main(strength, study, curves, options, fits_path, bands_path)``.
"""

import sys

import pandas as pd

from rockshear.analysis.lab import reference_for
from rockshear.analysis.strength import bootstrap_envelope, envelope_fits
from rockshear.store.io import write_table


def main(strength, study, curves, options, fits_path, bands_path, stream=sys.stderr):
    """``strength``: the strength table's file; ``study``, ``curves``: the laboratory files
    (``curves`` None without measured curves); ``options``: the analysis slice."""
    analysis = options["analysis"]
    table = pd.read_csv(strength)
    reference = reference_for(study, curves, analysis, options["box_width"])
    samples, seed = analysis["bootstrap_samples"], analysis["bootstrap_seed"]
    fits = envelope_fits(table, reference, samples, seed)
    bands = bootstrap_envelope(table, samples, seed)
    write_table(fits, fits_path)
    write_table(bands, bands_path)
    print(fits.to_string(), file=stream)
    print(f"bootstrap bands: {len(bands)} rows", file=stream)
    return fits, bands


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        sm.input.strength,
        sm.input.study,
        getattr(sm.input, "curves", None),
        sm.params.options,
        sm.output.fits,
        sm.output.bands,
    )
