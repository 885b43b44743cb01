"""rockshear: numerical direct-shear campaigns on crushed rock with a numba DEM engine."""

__version__ = "0.1.0"

_READING = ("open_run", "open_campaign", "snapshot_spheres", "snapshot_contacts")


def __getattr__(name):
    """The reading API (rockshear.open_run...), imported on first use: ``import rockshear``
    stays light."""
    if name in _READING:
        from . import reading

        return getattr(reading, name)
    raise AttributeError(f"module 'rockshear' has no attribute {name!r}")
