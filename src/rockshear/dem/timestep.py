"""Critical time step of the explicit scheme.

For one body against its stiffest possible contact K (the series combination of its own
stiffness with the stiffest partner in the scene, a wall when walls are stiffer):

    translation  dt_t = sqrt(m / K)
    rotation     dt_r = sqrt(I_min / (K l^2)),   l = max over members (|offset| + r)

(a contact at lever arm l of a clump adds K l^2 of rotational stiffness). The scene's
critical step is the smallest over bodies, normal and shear stiffness alike. A single
contact would be stable up to 2 sqrt(m/K) (STABILITY_BOUND x the critical step); part of
that factor 2 is kept in reserve for the several contacts a body carries in a dense
packing, and the step is ``time_step_safety`` x the critical step, below the bound. A step
at or above the bound is refused; below it, the energy balance is the check of stability.

Measured on the bench packing (700 gradation-A clumps, walls 10x stiffer, shearing, no
damping): energy balance within 2e-5 up to 1.5 x the critical step, unstable (balance
error 8%) at 2 x. Specimens consolidating under a plate (docs/numerics.md) are stricter:
at 1.5 x none came to rest, at 1.25 x one of 24 did not, at 1 x all did. For gradation A
the critical step is about 4.5e-6 s, so the study's 1e-5 s is refused, as it should be.
"""

import numpy as np

from .contact import series_stiffness

# one body on one contact of stiffness K: the central difference is stable for
# dt < 2 / omega = 2 sqrt(m / K)
STABILITY_BOUND = 2.0


def critical_time_step(bodies, spheres, walls):
    """(dt_critical, reason): the critical step and which body and motion set it."""
    partner_kn = spheres.normal_stiffness.max()
    partner_ks = spheres.shear_stiffness.max()
    if walls.centre.shape[0]:
        partner_kn = max(partner_kn, walls.normal_stiffness.max())
        partner_ks = max(partner_ks, walls.shear_stiffness.max())
    stiffest = np.maximum(
        series_stiffness(spheres.normal_stiffness, partner_kn),
        series_stiffness(spheres.shear_stiffness, partner_ks),
    )
    best = (np.inf, "")
    for b in range(bodies.mass.shape[0]):
        members = slice(bodies.first_sphere[b], bodies.first_sphere[b + 1])
        k = stiffest[members].max()
        lever = (np.linalg.norm(spheres.offset[members], axis=1) + spheres.radius[members]).max()
        translation = np.sqrt(bodies.mass[b] / k)
        rotation = np.sqrt(bodies.principal_inertia[b].min() / (k * lever**2))
        if translation < best[0]:
            best = (translation, f"translation of body {b}, m = {bodies.mass[b]:.3g} kg")
        if rotation < best[0]:
            best = (rotation, f"rotation of body {b}, lever arm {lever:.3g} m")
    return float(best[0]), best[1]
