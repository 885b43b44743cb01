"""The shear runs' time-step safety factor, by contact stiffness.

dt = safety x the critical step. At k <= ``engine.soft_contact_stiffness`` (1e8 N/m, the
study's stiffness) a factor of 1 changes no answer beyond the seeds' scatter and keeps the
energy balance within 0.3 % (docs/numerics.md: 4 seeds x 3 gradations x 2 stresses), while
at 1.25 a specimen already rang under the plate instead of coming to rest; at 1e9 a factor
of 1 doubles the servo's noise, so stiffer runs keep ``engine.time_step_safety``."""


def run_time_step_safety(engine, stiffness):
    """The factor of a shear run at particle stiffness ``stiffness`` (N/m); ``engine`` is
    the config's engine section."""
    if float(stiffness) <= engine["soft_contact_stiffness"]:
        return engine["soft_contact_time_step_safety"]
    return engine["time_step_safety"]
