"""engine.threads: validated, left out of the config slices (a thread count reruns
nothing), and passed on to the engine by the CLI, the rule scripts and the protocol."""

import numba
import pytest

from rockshear.cli import build_parser
from rockshear.dem.scene import Scene
from rockshear.pipeline import stages
from rockshear.pipeline.config import ConfigError, validate
from rockshear.protocol.specimen import _preparation_simulation


def test_threads_default_to_one_and_must_be_a_positive_integer():
    assert validate({})["engine"]["threads"] == 1
    assert validate({"engine": {"threads": 4}})["engine"]["threads"] == 4
    for bad in (0, 1.5, "two"):
        with pytest.raises(ConfigError, match="threads"):
            validate({"engine": {"threads": bad}})


def test_the_thread_count_is_not_part_of_what_a_job_depends_on():
    one, four = validate({}), validate({"engine": {"threads": 4}})
    for part in (stages.shear_slice, lambda c: stages.specimen_slice(c, "A")):
        assert part(one) == part(four)
        assert "threads" not in part(four)["engine"]
        assert "dt" in part(four)["engine"]  # the rest of the section stays


@pytest.mark.parametrize(
    "engine",
    [
        {"time_step_safety": 1.0},
        {"soft_contact_time_step_safety": 0.5},
        {"soft_contact_stiffness": 5e8},
    ],
)
def test_the_runs_time_step_safety_reruns_runs_not_specimens(engine):
    default, whole = validate({}), validate({"engine": engine})
    assert stages.shear_slice(default) != stages.shear_slice(whole)
    assert stages.specimen_slice(default, "A") == stages.specimen_slice(whole, "A")
    finer = validate({"specimen": {"time_step_safety": 0.4}})
    assert stages.specimen_slice(default, "A") != stages.specimen_slice(finer, "A")


@pytest.mark.parametrize("command", ["bench", "specimen --gradation A -o x.nc", "shear s.nc"])
def test_the_commands_that_simulate_take_threads(command):
    extra = " --normal-stress-kpa 50 -o r.nc" if command.startswith("shear") else ""
    args = build_parser().parse_args([*f"{command}{extra} --threads 3".split()])
    assert args.threads == 3


def test_the_preparation_engine_gets_the_configured_threads():
    scene = Scene((-0.1,) * 3, (0.1,) * 3)
    scene.add_sphere((0.0, 0.0, 0.0), 0.01, 2650.0)
    sim = _preparation_simulation(scene, validate({"engine": {"threads": 2}}), 0.7)
    assert sim.threads == min(2, numba.config.NUMBA_NUM_THREADS)


def test_soft_contacts_take_their_own_time_step_safety():
    """At the study's 1e8 N/m and below the runs step at 1 x the critical step; the
    calibration's stiffer runs keep 0.5 (docs/numerics.md)."""
    from rockshear.protocol.time_step import run_time_step_safety

    engine = validate({})["engine"]
    assert [run_time_step_safety(engine, k) for k in (1e7, 1e8, 5e8, 1e9)] == [1, 1, 0.5, 0.5]
    engine = validate({"engine": {"soft_contact_stiffness": 5e8}})["engine"]
    assert run_time_step_safety(engine, 5e8) == 1.0
