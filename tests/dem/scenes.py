"""Scene pieces shared by the verification tests."""

import math

import numpy as np

from rockshear.dem.clump import scale_clump
from rockshear.dem.scene import Scene
from rockshear.dem.vector import random_rotation
from rockshear.protocol.templates import default_templates

RHO = 2650.0
RADIUS = 0.01
VOLUME = 4.0 / 3.0 * math.pi * RADIUS**3
TEMPLATES = default_templates()


def add_closed_box(scene, half, friction=0.3, kn=1e9):
    """Six walls enclosing the cube [-half, half]^3, normals pointing inwards."""
    for centre, normal, axis in [
        ((0, 0, -half), (0, 0, 1), (1, 0, 0)),
        ((0, 0, half), (0, 0, -1), (1, 0, 0)),
        ((-half, 0, 0), (1, 0, 0), (0, 1, 0)),
        ((half, 0, 0), (-1, 0, 0), (0, 1, 0)),
        ((0, -half, 0), (0, 1, 0), (0, 0, 1)),
        ((0, half, 0), (0, -1, 0), (0, 0, 1)),
    ]:
        scene.add_wall(centre, normal, axis, half, half, friction=friction, normal_stiffness=kn)


def clump_gas(seed=7, per_side=4, layers=3):
    """Clumps of the four shapes on a tight lattice in a closed frictional box, with random
    sizes, orientations and velocities, under gravity: many pair and wall contacts open and
    close within a few hundred steps."""
    rng = np.random.default_rng(seed)
    bound = max(
        float(np.max(np.linalg.norm(c.offsets, axis=1) + c.radii))
        for c in (scale_clump(t, 1.2 * VOLUME, RHO) for t in TEMPLATES)
    )
    spacing = 2.0 * bound
    half = per_side * spacing / 2
    scene = Scene((-half - 0.01,) * 3, (half + 0.01,) * 3)
    for t in TEMPLATES:
        scene.add_template(t)
    add_closed_box(scene, half, friction=0.5, kn=1e8)
    sites = (np.arange(per_side) + 0.5) * spacing - half
    k = 0
    for z in sites[:layers]:
        for x in sites:
            for y in sites:
                scene.add_clump(
                    TEMPLATES[k % len(TEMPLATES)].name,
                    (x, y, z),
                    VOLUME * rng.uniform(0.8, 1.2),
                    RHO,
                    rotation=random_rotation(rng),
                    friction=0.6,
                    normal_stiffness=1e7,
                    velocity=rng.normal(0.0, 0.2, 3),
                    angular_velocity=rng.normal(0.0, 10.0, 3),
                )
                k += 1
    return scene
