"""The shear runs' box velocity, held within the quasi-static regime.

The inertial number of a direct shear test, I = gamma_dot d_mean sqrt(rho_s / sigma_n)
with gamma_dot = v / H (H the specimen height), compares the time a particle takes to
rearrange under the confining pressure with the time the shearing gives it (GDR MiDi 2004;
da Cruz et al. 2005). Below about 1e-3 a granular material shears quasi-statically: its
strength no longer depends on the rate. At one box velocity, I grows as the normal stress
falls and the particles grow, so the study's campaign at 0.025 m/s is quasi-static for A at
every stress but not for C at 50 and 100 kPa (I = 1.44e-3 and 1.02e-3).

A run therefore shears at ``test.shear_velocity`` or, where that would put I above
``test.max_inertial_number``, at the velocity that gives I = max_inertial_number: the
fastest quasi-static one. ``max_inertial_number: null`` shears every run at
``shear_velocity`` (a smoke test, or a rate study)."""

import math


def inertial_number(velocity, height, d_mean, solid_density, normal_stress):
    """I of shearing at box velocity ``velocity`` (m/s) a specimen of height ``height`` (m),
    mean parent diameter ``d_mean`` (m) and solid density ``solid_density`` (kg/m3) under
    ``normal_stress`` (Pa)."""
    return velocity / height * d_mean * math.sqrt(solid_density / normal_stress)


def run_shear_velocity(test, height, d_mean, solid_density, normal_stress):
    """The box velocity (m/s) of a run; ``test`` is the config's test section. Never above
    ``shear_velocity``; where the cap applies, the largest float whose inertial number does
    not exceed ``max_inertial_number`` (so the quality gate at that value sees it pass)."""
    velocity = float(test["shear_velocity"])
    limit = test.get("max_inertial_number")
    if limit is None:
        return velocity
    if inertial_number(velocity, height, d_mean, solid_density, normal_stress) <= limit:
        return velocity
    capped = limit / inertial_number(1.0, height, d_mean, solid_density, normal_stress)
    while inertial_number(capped, height, d_mean, solid_density, normal_stress) > limit:
        capped = math.nextafter(capped, 0.0)
    return capped
