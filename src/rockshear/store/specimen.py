"""The specimen record: what a specimen file holds (no engine imports, so that reading one
loads neither numba nor the protocol)."""

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Specimen:
    """A generated specimen: clump poses and what is needed to rebuild it exactly."""

    gradation: str
    seed: int
    position: np.ndarray  # (n, 3) m
    template_orientation: np.ndarray  # (n, 4) template frame -> world quaternion
    template: np.ndarray  # (n,) int index into template_names
    parent_diameter: np.ndarray  # (n,) m
    mass: np.ndarray  # (n,) kg
    template_names: list
    template_members: list  # per template (k, 4) [x, y, z, radius]
    top_plate_z: float
    metadata: dict = field(default_factory=dict)
