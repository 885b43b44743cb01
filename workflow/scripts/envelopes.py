"""Snakemake wrapper: power-law envelopes (DEM and laboratory) and bootstrap bands."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import pandas as pd  # noqa: E402

from rockshear.analysis.lab import reference_for  # noqa: E402
from rockshear.analysis.strength import bootstrap_envelope, envelope_fits  # noqa: E402
from rockshear.store.io import write_table  # noqa: E402

sm = snakemake  # noqa: F821
options = sm.params.options["analysis"]
strength = pd.read_csv(sm.input.strength)
reference = reference_for(
    sm.input.study,
    getattr(sm.input, "curves", None),
    sm.params.options["analysis"],
    sm.params.options["box_width"],
)
fits = envelope_fits(strength, reference, options["bootstrap_samples"], options["bootstrap_seed"])
bands = bootstrap_envelope(strength, options["bootstrap_samples"], options["bootstrap_seed"])
write_table(fits, sm.output.fits)
write_table(bands, sm.output.bands)
print(fits.to_string(), file=sys.stderr)
print(f"bootstrap bands: {len(bands)} rows", file=sys.stderr)
