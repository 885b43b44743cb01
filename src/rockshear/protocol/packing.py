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


class _PlacedSpheres:
    """Centres and radii of the member spheres placed so far, in arrays that grow by
    doubling (appending by copying would cost O(N^2) for N clumps)."""

    def __init__(self):
        self._centres, self._radii, self.n = np.empty((64, 3)), np.empty(64), 0

    @property
    def centres(self):
        return self._centres[: self.n]

    @property
    def radii(self):
        return self._radii[: self.n]

    def add(self, centres, radii):
        k = self.n + len(radii)
        if k > len(self._radii):
            size = max(2 * len(self._radii), k)
            self._centres = np.resize(self._centres, (size, 3))
            self._radii = np.resize(self._radii, size)
        self._centres[self.n : k] = centres
        self._radii[self.n : k] = radii
        self.n = k


def place_clumps_in_column(scene, box, diameters, templates, rng, density, gap=0.001, **material):
    """Add one clump per parent diameter; returns (template name of each clump, column top z).

    ``gap`` (m) is the smallest clearance between member spheres of different clumps and
    between clumps and the box walls. Raises ValueError if a clump cannot be placed.
    """
    properties = {t.name: union_mass_properties(t.centres, t.radii) for t in templates}
    placed = _PlacedSpheres()
    band_floor = 0.0
    # the column climbs: a sphere more than `window` below the band floor is out of reach of
    # every later clump, so the spheres placed before the first one above it are skipped
    largest = max(
        float(np.max(np.linalg.norm(o, axis=1) + r))
        for o, r in (
            _clump_in_world(t, properties[t.name], np.pi / 6.0 * max(diameters) ** 3, np.eye(3))
            for t in templates
        )
    )
    window = 4.0 * largest + 3.0 * gap
    skipped = 0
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
        # as in place_clumps_in_box: a placed sphere farther than this along x or y is clear
        # of every member by more than the gap, so only the others are checked
        reach = np.linalg.norm(offsets, axis=1).max() + radii.max() + gap + 1e-3
        for attempt in range(10_000):
            centre = np.array(
                [
                    rng.uniform(-low[0], box.length - high[0]),
                    rng.uniform(-low[1], box.width - high[1]),
                    band_floor - low[2] + rng.uniform(0.0, band),
                ]
            )
            members = centre + offsets
            while skipped < placed.n and placed.centres[skipped, 2] < band_floor - window:
                skipped += 1
            placed_centres, placed_radii = placed.centres[skipped:], placed.radii[skipped:]
            nearby = np.abs(placed_centres[:, 2] - centre[2]) < band + 2 * radii.max() + gap
            nearby[nearby] = np.all(
                np.abs(placed_centres[nearby, :2] - centre[:2])
                < reach + placed_radii[nearby][:, None],
                axis=1,
            )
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
        placed.add(members, radii)
        names.append(template.name)
    return names, float((placed.centres[:, 2] + placed.radii).max())


def place_clumps_in_box(
    scene, box, diameters, templates, rng, density, scale, gap=0.0005, **material
):
    """Add one clump per parent diameter at ``scale`` x its size, at uniformly random positions
    inside the box below its height (random sequential insertion, no overlap); returns the
    template name of each clump. Radius expansion then grows them by 1 / ``scale``.

    Raises ValueError if a clump finds no room (``scale`` too large for the box).
    """
    properties = {t.name: union_mass_properties(t.centres, t.radii) for t in templates}
    placed = _PlacedSpheres()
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
            placed_centres, placed_radii = placed.centres, placed.radii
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
        placed.add(members, radii)
        names.append(template.name)
    return names
