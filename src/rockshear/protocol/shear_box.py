"""The large direct-shear box as rectangular walls.

Coordinates (m): x across the box (length L), y the shear direction (width B), z up. The
lower box (bottom and four sides up to the shear plane) is fixed; the upper box (four
sides from the shear plane up) and the top plate translate in +y; the top plate is also
servo-controlled in z. Two horizontal wing plates at the shear plane close the gaps that
open as the boxes misalign: one hangs from the upper box at y < delta (facing down), one
is fixed to the lower box at y > B (facing up). All normals point into the specimen.
"""

from dataclasses import dataclass

import numpy as np

UPPER_BOX = ("upper_front", "upper_back", "upper_left", "upper_right", "upper_wing")
MOVING_WITH_UPPER_BOX = (*UPPER_BOX, "top_plate")


@dataclass(frozen=True)
class ShearBox:
    length: float = 0.30  # x, m
    width: float = 0.30  # y (shear direction), m
    height: float = 0.20  # specimen height, m
    wing_length: float = 0.06  # m, must exceed the largest shear displacement
    wall_height: float = 0.60  # m, upper-box walls reach this z (room to deposit)

    @property
    def shear_plane(self):
        return 0.5 * self.height

    def domain(self, margin=0.05):
        lo = np.array([-margin, -self.wing_length - margin, -margin])
        hi = np.array(
            [
                self.length + margin,
                self.width + self.wing_length + margin,
                self.wall_height + margin,
            ]
        )
        return lo, hi

    def add_walls(self, scene, top_plate_z, **material):
        """Add the 12 walls to the scene; returns {name: wall index}."""
        L, B, zs, H = self.length, self.width, self.shear_plane, self.wall_height
        hz_low, hz_up = 0.5 * zs, 0.5 * (H - zs)
        ex, ey, ez = np.eye(3)
        walls = {}

        def wall(name, centre, normal, axis_u, half_u, half_v):
            walls[name] = scene.add_wall(centre, normal, axis_u, half_u, half_v, **material)

        wall("bottom", [L / 2, B / 2, 0.0], ez, ex, L / 2, B / 2)
        wall("lower_front", [L / 2, 0.0, hz_low], ey, ez, hz_low, L / 2)
        wall("lower_back", [L / 2, B, hz_low], -ey, ex, L / 2, hz_low)
        wall("lower_left", [0.0, B / 2, hz_low], ex, ey, B / 2, hz_low)
        wall("lower_right", [L, B / 2, hz_low], -ex, ez, hz_low, B / 2)
        wall(
            "lower_wing", [L / 2, B + self.wing_length / 2, zs], ez, ex, L / 2, self.wing_length / 2
        )
        wall("upper_front", [L / 2, 0.0, zs + hz_up], ey, ez, hz_up, L / 2)
        wall("upper_back", [L / 2, B, zs + hz_up], -ey, ex, L / 2, hz_up)
        wall("upper_left", [0.0, B / 2, zs + hz_up], ex, ey, B / 2, hz_up)
        wall("upper_right", [L, B / 2, zs + hz_up], -ex, ez, hz_up, B / 2)
        wall("upper_wing", [L / 2, -self.wing_length / 2, zs], -ez, ex, L / 2, self.wing_length / 2)
        wall("top_plate", [L / 2, B / 2, top_plate_z], -ez, ex, L / 2, B / 2)
        return walls
