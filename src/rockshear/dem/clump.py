"""Mass properties of clumps: rigid bodies made of overlapping spheres.

A clump template is a set of member spheres (centres ``c_i``, radii ``r_i``) in template units.
The body it represents is the UNION of the spheres, so a region covered by two members counts
once. This module computes, for unit density (multiply by the density ``rho`` in kg/m^3 to get
kg and kg m^2 once the template is scaled to metres):

* the volume ``V = integral dV``,
* the centroid ``x_c = (1/V) integral x dV``,
* the inertia tensor about the centroid ``I = integral (|r|^2 E - r r^T) dV`` with
  ``r = x - x_c`` and ``E`` the 3x3 identity,
* the principal moments (ascending eigenvalues of ``I``) and the principal axes (the matching
  eigenvectors, stored as COLUMNS, with the last one flipped if needed so the frame is
  right-handed).

Union integration (column method)
---------------------------------
The (x, y) footprint of the union's bounding box is cut into ``N x N`` cells. Through the centre
``(x, y)`` of each cell runs a vertical column; member ``i`` occupies the z-interval
``z_i -+ sqrt(r_i^2 - (x - x_i)^2 - (y - y_i)^2)`` of it. The intervals are merged (this is where
overlap is counted once) and ``1``, ``z``, ``z^2`` are integrated exactly over the merged
intervals:

    L = sum (b - a),   Z1 = sum (b^2 - a^2) / 2,   Z2 = sum (b^3 - a^3) / 3.

The column values are summed with the 2-D midpoint rule into the ten moments ``V``,
``integral x``, ``integral y``, ``integral z``, ``integral x^2``, ``integral y^2``,
``integral z^2``, ``integral xy``, ``integral xz``, ``integral yz``. In ``integral x^2`` the cell
contributes ``(x^2 + h_x^2 / 12) L h_x h_y``, the exact x^2-average over the cell, which removes
the midpoint rule's systematic term. The grid is doubled from ``N = 128`` until the relative
change of the volume and of every principal moment between two successive grids is at most the
requested tolerance; the finer result is returned and that change is reported as
``MassProperties.convergence``. Because the column lengths have square-root edges the midpoint
error falls roughly like ``N^-1.5`` to ``N^-2``, so the returned (finer) result is normally well
inside the tolerance.

Legacy PFC3D values
-------------------
PFC3D's classic clump logic sums the member spheres as if they were separate bodies, counting
overlaps twice: ``V_sum = sum 4/3 pi r_i^3``, centroid ``sum V_i c_i / V_sum``, and
``I = sum [2/5 V_i r_i^2 E + V_i (|d_i|^2 E - d_i d_i^T)]`` with ``d_i`` the member offset from
that centroid (parallel-axis theorem). To keep the clump mass right, PFC practice lowers the
density given to the spheres (eq. (2) of the reference study):

    rho_clump = (V_clump / sum V_b) * rho_b

so that ``rho_clump * sum V_b = rho_b * V_clump``. The mass is then correct by construction, but
the inertia (and the centroid) still carry the double-counted overlaps.

Scaling
-------
A template scaled by the length factor ``s`` has volume ``s^3 V``; the unit-density moments scale
as ``s^5``. ``scale_clump`` picks ``s = (V_target / V)^(1/3)`` so the union volume equals the
target volume (m^3), and returns the members in the principal body frame (union centroid at the
origin, axes along the principal axes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = [
    "ClumpTemplate",
    "MassProperties",
    "ScaledClump",
    "lens_union_volume",
    "pfc_clump_density",
    "scale_clump",
    "sum_of_spheres_properties",
    "union_mass_properties",
]

# First grid of the refinement; 128 x 128 already puts a single sphere within ~3e-4.
_FIRST_GRID = 128
# Last grid tried before giving up (16.8 M columns: about a second for a few spheres).
_MAX_GRID = 4096


def _read_only(array: np.ndarray) -> np.ndarray:
    """A private float64 copy that cannot be changed in place (the dataclasses are frozen)."""
    copy = np.array(array, dtype=np.float64, copy=True)
    copy.setflags(write=False)
    return copy


def _validated_members(centres, radii, owner: str) -> tuple[np.ndarray, np.ndarray]:
    """Check member centres (k, 3) and radii (k,); messages name ``owner`` and the field."""
    try:
        centres = np.asarray(centres, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{owner}: centres must be numeric, got {centres!r}") from exc
    try:
        radii = np.asarray(radii, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{owner}: radii must be numeric, got {radii!r}") from exc
    if centres.ndim != 2 or centres.shape[1] != 3:
        raise ValueError(f"{owner}: centres must have shape (k, 3), got {centres.shape}")
    k = centres.shape[0]
    if k < 1:
        raise ValueError(f"{owner}: centres must hold at least one member sphere, got 0")
    if radii.shape != (k,):
        raise ValueError(
            f"{owner}: radii must have shape (k,) = ({k},) to match centres, got {radii.shape}"
        )
    bad_centres = np.flatnonzero(~np.all(np.isfinite(centres), axis=1))
    if bad_centres.size:
        i = int(bad_centres[0])
        raise ValueError(f"{owner}: centres must be finite, got {centres[i]} at member {i}")
    bad_radii = np.flatnonzero(~np.isfinite(radii))
    if bad_radii.size:
        i = int(bad_radii[0])
        raise ValueError(f"{owner}: radii must be finite, got {radii[i]} at member {i}")
    bad_radii = np.flatnonzero(radii <= 0.0)
    if bad_radii.size:
        i = int(bad_radii[0])
        raise ValueError(f"{owner}: radii must be positive, got {radii[i]} at member {i}")
    return centres, radii


def _positive(value, field: str, owner: str) -> float:
    """A finite, strictly positive float, or ValueError naming the field."""
    try:
        value = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{owner}: {field} must be a number, got {value!r}") from exc
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{owner}: {field} must be positive and finite, got {value}")
    return value


@dataclass(frozen=True, eq=False)
class ClumpTemplate:
    """Member spheres of a clump in template units (the shape; size is set by scale_clump)."""

    name: str
    centres: np.ndarray  # (k, 3) float64, template units
    radii: np.ndarray  # (k,) float64, template units

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"clump template name must be a non-empty string, got {self.name!r}")
        centres, radii = _validated_members(
            self.centres, self.radii, f"clump template {self.name!r}"
        )
        object.__setattr__(self, "centres", _read_only(centres))
        object.__setattr__(self, "radii", _read_only(radii))

    @property
    def n_members(self) -> int:
        return int(self.radii.shape[0])


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Unit-density mass properties (multiply volume and inertia by the density)."""

    volume: float
    centroid: np.ndarray  # (3,) template frame
    inertia_tensor: np.ndarray  # (3, 3) about the centroid, template axes, unit density
    principal_moments: np.ndarray  # (3,) ascending, unit density
    principal_axes: np.ndarray  # (3, 3) columns are the principal axes, det = +1
    convergence: float  # relative change over the last refinement; 0.0 for closed forms


def _principal_frame(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ascending principal moments and right-handed principal axes (columns)."""
    inertia = 0.5 * (inertia + inertia.T)  # eigh reads one triangle; symmetrise round-off first
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0.0:
        axes[:, -1] = -axes[:, -1]
    return moments, axes


def _inertia_from_moments(moments: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume, centroid and central inertia tensor from the ten raw moments (see kernel)."""
    volume = moments[0]
    centroid = moments[1:4] / volume
    second = np.array(
        [
            [moments[4], moments[7], moments[8]],
            [moments[7], moments[5], moments[9]],
            [moments[8], moments[9], moments[6]],
        ]
    )
    # Central second moments (shift theorem), then I = tr(C) E - C.
    central = second - volume * np.outer(centroid, centroid)
    inertia = np.trace(central) * np.eye(3) - central
    return float(volume), centroid, inertia


def _properties(volume, centroid, inertia, convergence) -> MassProperties:
    moments, axes = _principal_frame(inertia)
    return MassProperties(
        volume=float(volume),
        centroid=_read_only(centroid),
        inertia_tensor=_read_only(0.5 * (inertia + inertia.T)),
        principal_moments=_read_only(moments),
        principal_axes=_read_only(axes),
        convergence=float(convergence),
    )


@njit(cache=True)
def _column_moments(centres, radii, x0, y0, hx, hy, n):  # pragma: no cover - compiled
    """Ten raw moments of the union by n x n midpoint columns with exact z-integration.

    Order: V, Sx, Sy, Sz, Sxx, Syy, Szz, Sxy, Sxz, Syz (S = integral over the union).
    """
    k = radii.shape[0]
    out = np.zeros(10)
    active = np.empty(k, np.int64)
    lower = np.empty(k)
    upper = np.empty(k)
    r2 = radii * radii
    var_x = hx * hx / 12.0
    var_y = hy * hy / 12.0
    for i in range(n):
        x = x0 + (i + 0.5) * hx
        # Members reaching this row: skips most of the work for elongated clumps.
        n_active = 0
        for s in range(k):
            dx = x - centres[s, 0]
            if dx * dx < r2[s]:
                active[n_active] = s
                n_active += 1
        if n_active == 0:
            continue
        for j in range(n):
            y = y0 + (j + 0.5) * hy
            n_int = 0
            for a in range(n_active):
                s = active[a]
                dx = x - centres[s, 0]
                dy = y - centres[s, 1]
                h2 = r2[s] - dx * dx - dy * dy
                if h2 > 0.0:
                    h = math.sqrt(h2)
                    lo = centres[s, 2] - h
                    # Insertion sort by lower end: k is small, and merging needs the order.
                    p = n_int
                    while p > 0 and lower[p - 1] > lo:
                        lower[p] = lower[p - 1]
                        upper[p] = upper[p - 1]
                        p -= 1
                    lower[p] = lo
                    upper[p] = centres[s, 2] + h
                    n_int += 1
            if n_int == 0:
                continue
            length = 0.0
            z1 = 0.0
            z2 = 0.0
            a_cur = lower[0]
            b_cur = upper[0]
            for q in range(1, n_int + 1):
                if q < n_int and lower[q] <= b_cur:
                    # Overlapping members: extend the merged interval, count the overlap once.
                    if upper[q] > b_cur:
                        b_cur = upper[q]
                    continue
                length += b_cur - a_cur
                z1 += 0.5 * (b_cur * b_cur - a_cur * a_cur)
                z2 += (b_cur * b_cur * b_cur - a_cur * a_cur * a_cur) / 3.0
                if q < n_int:
                    a_cur = lower[q]
                    b_cur = upper[q]
            out[0] += length
            out[1] += x * length
            out[2] += y * length
            out[3] += z1
            out[4] += (x * x + var_x) * length
            out[5] += (y * y + var_y) * length
            out[6] += z2
            out[7] += x * y * length
            out[8] += x * z1
            out[9] += y * z1
    return out * (hx * hy)


def _union_on_grid(centres, radii, n):
    """Volume, centroid, central inertia of the union on an n x n column grid."""
    low = np.min(centres - radii[:, None], axis=0)
    high = np.max(centres + radii[:, None], axis=0)
    # Integrate about the box centre so the shift to the centroid loses no digits.
    reference = 0.5 * (low + high)
    local = np.ascontiguousarray(centres - reference)
    hx = (high[0] - low[0]) / n
    hy = (high[1] - low[1]) / n
    moments = _column_moments(
        local,
        np.ascontiguousarray(radii),
        float(low[0] - reference[0]),
        float(low[1] - reference[1]),
        float(hx),
        float(hy),
        int(n),
    )
    volume, centroid, inertia = _inertia_from_moments(moments)
    return volume, centroid + reference, inertia


def union_mass_properties(centres, radii, tolerance=1e-3) -> MassProperties:
    """Unit-density mass properties of the union of spheres (overlaps counted once).

    Column integration (module docstring), grid doubled from 128 x 128 until the relative change
    of the volume and of each principal moment is <= ``tolerance``. Raises RuntimeError if that
    is not reached by the 4096 x 4096 grid (tolerances much below ~1e-6 are out of reach).
    """
    owner = "union_mass_properties"
    centres, radii = _validated_members(centres, radii, owner)
    tolerance = _positive(tolerance, "tolerance", owner)
    if tolerance >= 1.0:
        raise ValueError(f"{owner}: tolerance must be below 1 (relative), got {tolerance}")

    if len(radii) == 1:  # one sphere: the closed form, centroid exactly at its centre
        return _single_sphere_properties(centres[0], radii[0])
    n = _FIRST_GRID
    previous = _union_on_grid(centres, radii, n)
    previous_moments = np.linalg.eigvalsh(previous[2])
    change = math.inf
    while n < _MAX_GRID:
        n *= 2
        current = _union_on_grid(centres, radii, n)
        current_moments = np.linalg.eigvalsh(current[2])
        change = max(
            abs(current[0] - previous[0]) / current[0],
            float(np.max(np.abs(current_moments - previous_moments) / current_moments)),
        )
        if change <= tolerance:
            return _properties(*current, change)
        previous, previous_moments = current, current_moments
    raise RuntimeError(
        f"{owner}: not converged to tolerance {tolerance} by a {_MAX_GRID} x {_MAX_GRID} grid "
        f"(last relative change {change:.3g})"
    )


def _single_sphere_properties(centre, radius) -> MassProperties:
    """V = 4/3 pi r^3 and I = 2/5 V r^2 about the centre (unit density)."""
    volume = 4.0 / 3.0 * np.pi * radius**3
    return _properties(volume, np.array(centre), 0.4 * volume * radius**2 * np.eye(3), 0.0)


def sum_of_spheres_properties(centres, radii) -> MassProperties:
    """Legacy PFC3D values: every member counted as a full sphere (overlaps counted twice).

    ``V = sum 4/3 pi r_i^3``, centroid ``sum V_i c_i / V``, and about that centroid
    ``I = sum [2/5 V_i r_i^2 E + V_i (|d_i|^2 E - d_i d_i^T)]``, ``d_i = c_i - centroid``.
    """
    centres, radii = _validated_members(centres, radii, "sum_of_spheres_properties")
    volumes = 4.0 / 3.0 * np.pi * radii**3
    volume = float(np.sum(volumes))
    centroid = volumes @ centres / volume
    d = centres - centroid
    own = np.sum(0.4 * volumes * radii**2)  # each sphere about its own centre: 2/5 m r^2
    inertia = (own + np.sum(volumes * np.sum(d * d, axis=1))) * np.eye(3)
    inertia -= (volumes[:, None] * d).T @ d  # parallel-axis products: -sum m d d^T
    return _properties(volume, centroid, inertia, 0.0)


def pfc_clump_density(union_volume, sum_of_spheres_volume, sphere_density) -> float:
    """Density given to the member spheres in PFC practice, eq. (2) of the reference study.

        rho_clump = (V_clump / sum V_b) * rho_b

    ``V_clump`` is the clump (union) volume, ``sum V_b`` the summed member-sphere volumes and
    ``rho_b`` the sphere (rock) density, so ``rho_clump * sum V_b = rho_b * V_clump``: the
    summed spheres then carry the right clump mass.
    """
    owner = "pfc_clump_density"
    union_volume = _positive(union_volume, "union_volume", owner)
    sum_of_spheres_volume = _positive(sum_of_spheres_volume, "sum_of_spheres_volume", owner)
    sphere_density = _positive(sphere_density, "sphere_density", owner)
    return union_volume / sum_of_spheres_volume * sphere_density


def lens_union_volume(r1, r2, distance) -> float:
    """Closed-form volume of the union of two spheres with centres ``distance`` apart.

    ``V = V1 + V2 - V_lens`` with the intersection (lens) volume, for
    ``|r1 - r2| < d < r1 + r2``,

        V_lens = pi (r1 + r2 - d)^2 (d^2 + 2 d r2 - 3 r2^2 + 2 d r1 + 6 r1 r2 - 3 r1^2) / (12 d);

    no overlap (``d >= r1 + r2``) gives ``V1 + V2`` and containment (``d <= |r1 - r2|``) gives
    the larger sphere.
    """
    owner = "lens_union_volume"
    r1 = _positive(r1, "r1", owner)
    r2 = _positive(r2, "r2", owner)
    try:
        d = float(distance)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{owner}: distance must be a number, got {distance!r}") from exc
    if not (math.isfinite(d) and d >= 0.0):
        raise ValueError(f"{owner}: distance must be non-negative and finite, got {d}")
    v1 = 4.0 / 3.0 * math.pi * r1**3
    v2 = 4.0 / 3.0 * math.pi * r2**3
    if d >= r1 + r2:
        return v1 + v2
    if d <= abs(r1 - r2):
        return max(v1, v2)
    lens = (
        math.pi
        * (r1 + r2 - d) ** 2
        * (d * d + 2.0 * d * r2 - 3.0 * r2 * r2 + 2.0 * d * r1 + 6.0 * r1 * r2 - 3.0 * r1 * r1)
        / (12.0 * d)
    )
    return v1 + v2 - lens


@dataclass(frozen=True, eq=False)
class ScaledClump:
    """A template sized to a target volume, in its principal body frame (SI units)."""

    offsets: np.ndarray  # (k, 3) member centres, body frame, union centroid at the origin, m
    radii: np.ndarray  # (k,) m
    mass: float  # kg
    principal_inertia: np.ndarray  # (3,) kg m^2, body frame, same axis order as offsets
    template_to_body: np.ndarray  # (3, 3) R_tb = principal_axes.T
    scale: float  # length scale factor applied to the template
    legacy_mass: float  # eq. (2) density times summed sphere volume (= mass by construction)
    legacy_principal_inertia: np.ndarray  # (3,) summed-spheres inertia, body axes, diagonal


def scale_clump(
    template: ClumpTemplate,
    target_volume: float,
    density: float,
    properties: MassProperties | None = None,
) -> ScaledClump:
    """Scale ``template`` so its union volume is ``target_volume`` (m^3) at ``density`` (kg/m^3).

    ``scale = (target_volume / V)^(1/3)``, ``mass = density * target_volume``,
    principal inertia ``density * scale^5 * principal_moments``. Offsets are
    ``(centres - centroid) * scale @ R_tb.T`` with ``R_tb = principal_axes.T``.

    ``properties`` (the template's union properties) can be passed to skip recomputing them.
    The legacy values use the eq. (2) density ``rho_clump = V_clump / sum V_b * density`` on
    the summed spheres; their inertia is about the summed-spheres centroid (what PFC's legacy
    clump logic uses), rotated into the union's body axes and reduced to its diagonal.
    """
    owner = "scale_clump"
    if not isinstance(template, ClumpTemplate):
        raise ValueError(f"{owner}: template must be a ClumpTemplate, got {type(template)}")
    target_volume = _positive(target_volume, "target_volume", owner)
    density = _positive(density, "density", owner)
    if properties is None:
        properties = union_mass_properties(template.centres, template.radii)

    scale = (target_volume / properties.volume) ** (1.0 / 3.0)
    template_to_body = properties.principal_axes.T
    offsets = (template.centres - properties.centroid) * scale @ template_to_body.T

    legacy = sum_of_spheres_properties(template.centres, template.radii)
    legacy_volume = legacy.volume * scale**3
    legacy_density = pfc_clump_density(target_volume, legacy_volume, density)
    legacy_tensor = template_to_body @ legacy.inertia_tensor @ template_to_body.T
    return ScaledClump(
        offsets=_read_only(offsets),
        radii=_read_only(template.radii * scale),
        mass=density * target_volume,
        principal_inertia=_read_only(density * scale**5 * properties.principal_moments),
        template_to_body=_read_only(template_to_body),
        scale=float(scale),
        legacy_mass=legacy_density * legacy_volume,
        legacy_principal_inertia=_read_only(legacy_density * scale**5 * np.diag(legacy_tensor)),
    )
