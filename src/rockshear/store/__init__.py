"""Results on disk: netCDF specimens and runs, atomic writing, provenance. No engine imports."""
