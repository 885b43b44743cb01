"""Placing clumps without overlap in a column above the box floor.

Each parent sphere becomes a clump of a random template and a uniformly random orientation,
scaled so that its volume equals the parent's. Clumps are inserted one by one at random
positions in a thin horizontal band that climbs when the band is full (random sequential
insertion), checked sphere by sphere against every clump already placed, so the column is
overlap-free and about twice as dense as a lattice of bounding spheres.
"""

import numpy as np

from ..dem.clump import scale_clump, union_mass_properties
from ..dem.vector import random_rotation


def _clump_in_world(template, properties, volume, rotation):
    """Member centres (relative to the clump centroid, world axes) and radii of one clump."""
    clump = scale_clump(template, volume, 1.0, properties)
    body_to_world = rotation @ clump.template_to_body.T
    return clump.offsets @ body_to_world.T, clump.radii


def place_clumps_in_column(scene, box, diameters, templates, rng, density, gap=0.001, **material):
    """Add one clump per parent diameter; returns (template name of each clump, column top z).

    ``gap`` (m) is the smallest clearance between member spheres of different clumps and
    between clumps and the box walls. Raises ValueError if a clump cannot be placed.
    """
    properties = {t.name: union_mass_properties(t.centres, t.radii) for t in templates}
    placed_centres = np.empty((0, 3))
    placed_radii = np.empty(0)
    band_floor = 0.0
    names = []
    for d in diameters:
        template = templates[rng.integers(len(templates))]
        rotation = random_rotation(rng)
        offsets, radii = _clump_in_world(
            template, properties[template.name], np.pi / 6.0 * d**3, rotation
        )
        low = (offsets - radii[:, None]).min(axis=0) - gap
        high = (offsets + radii[:, None]).max(axis=0) + gap
        band = high[2] - low[2]
        for attempt in range(10_000):
            centre = np.array(
                [
                    rng.uniform(-low[0], box.length - high[0]),
                    rng.uniform(-low[1], box.width - high[1]),
                    band_floor - low[2] + rng.uniform(0.0, band),
                ]
            )
            members = centre + offsets
            nearby = np.abs(placed_centres[:, 2] - centre[2]) < band + 2 * radii.max() + gap
            if nearby.any():
                others = placed_centres[nearby]
                clearance = (
                    np.linalg.norm(members[:, None, :] - others[None, :, :], axis=2)
                    - radii[:, None]
                    - placed_radii[nearby][None, :]
                )
                if clearance.min() < gap:
                    if attempt % 40 == 39:
                        band_floor += 0.1 * d  # this band is full: climb
                    continue
            break
        else:
            raise ValueError("packing: could not place a clump after 10000 attempts")
        if centre[2] + high[2] > box.wall_height:
            raise ValueError(
                f"packing: the column reaches z = {centre[2] + high[2]:.3f} m, above the box walls"
                f" (wall_height = {box.wall_height} m)"
            )
        scene.add_clump(template.name, centre, np.pi / 6.0 * d**3, density, rotation, **material)
        placed_centres = np.vstack([placed_centres, members])
        placed_radii = np.concatenate([placed_radii, radii])
        names.append(template.name)
    return names, float((placed_centres[:, 2] + placed_radii).max())


def place_clumps_in_box(
    scene, box, diameters, templates, rng, density, scale, gap=0.0005, **material
):
    """Add one clump per parent diameter at ``scale`` x its size, at uniformly random positions
    inside the box below its height (random sequential insertion, no overlap); returns the
    template name of each clump. Radius expansion then grows them by 1 / ``scale``.

    Raises ValueError if a clump finds no room (``scale`` too large for the box).
    """
    properties = {t.name: union_mass_properties(t.centres, t.radii) for t in templates}
    placed_centres = np.empty((0, 3))
    placed_radii = np.empty(0)
    names = []
    for d in diameters:
        template = templates[rng.integers(len(templates))]
        rotation = random_rotation(rng)
        volume = np.pi / 6.0 * (scale * d) ** 3
        offsets, radii = _clump_in_world(template, properties[template.name], volume, rotation)
        low = (offsets - radii[:, None]).min(axis=0) - gap
        high = (offsets + radii[:, None]).max(axis=0) + gap
        # a placed sphere farther than this from the centre along any axis is clear of every
        # member by more than the gap (1 mm spare against rounding): checking only the
        # others decides exactly as checking all
        reach = np.linalg.norm(offsets, axis=1).max() + radii.max() + gap + 1e-3
        for _ in range(100_000):
            centre = rng.uniform(-low, np.array([box.length, box.width, box.height]) - high)
            members = centre + offsets
            if placed_radii.size == 0:
                break
            near = np.all(np.abs(placed_centres - centre) < reach + placed_radii[:, None], axis=1)
            if not near.any():
                break
            clearance = (
                np.linalg.norm(members[:, None, :] - placed_centres[near][None, :, :], axis=2)
                - radii[:, None]
                - placed_radii[near][None, :]
            )
            if clearance.min() >= gap:
                break
        else:
            raise ValueError(
                f"packing: no room for clump {len(names)} at {scale:g} x its size in the box; "
                "lower specimen.initial_scale"
            )
        scene.add_clump(template.name, centre, volume, density, rotation, **material)
        placed_centres = np.vstack([placed_centres, members])
        placed_radii = np.concatenate([placed_radii, radii])
        names.append(template.name)
    return names
