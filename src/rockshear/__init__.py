"""rockshear: numerical direct-shear campaigns on crushed rock with a numba DEM engine."""

__version__ = "0.1.0"
