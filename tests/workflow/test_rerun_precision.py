"""Reruns are precise (dry runs on the finished small campaign): a new stress plans only its
runs and what gathers them; a runtime setting, a key order or a comment in the engine plans
nothing; a template edit plans the specimens and everything downstream.

The code edits are made on a copy of the package put first on PYTHONPATH (an editable
install's path entry comes after it), never on the repository."""

import os
import shutil

import pytest
from campaign_helpers import (
    ROOT,
    SIMULATIONS,
    planned_jobs,
    simulations_and_aggregations,
    write_config,
)

pytestmark = pytest.mark.slow


def test_a_new_stress_plans_only_its_runs_and_what_gathers_them(workdir):
    write_config(workdir, lambda c: c["test"]["normal_stresses_kpa"].append(75))
    jobs = planned_jobs(workdir)
    # 2 gradations and 2 stiffnesses at 75 kPa, one seed; the calibration's run at the
    # campaign's stiffness is the campaign's A run
    assert simulations_and_aggregations(jobs) == {
        "campaign_run": 2,
        "calibration_run": 1,
        "aggregate_campaign": 1,
        "aggregate_calibration": 1,
    }
    assert "specimen" not in jobs


def test_a_checkpoint_setting_or_a_different_key_order_plans_nothing(workdir):
    def change(config):
        config["test"]["checkpoint_minutes"] = 0.5
        a = config["gradations"]["A"]
        config["gradations"]["A"] = {"d_max": a["d_max"], "d_min": a["d_min"]}
        config["test"] = dict(reversed(list(config["test"].items())))

    write_config(workdir, change)
    assert planned_jobs(workdir) == {}


@pytest.fixture
def package_copy(tmp_path):
    """A copy of src/rockshear, first on PYTHONPATH of the dry run."""
    src = tmp_path / "src"
    shutil.copytree(
        ROOT / "src" / "rockshear", src / "rockshear", ignore=shutil.ignore_patterns("__pycache__")
    )
    path = os.pathsep.join(filter(None, [str(src), os.environ.get("PYTHONPATH")]))
    return src / "rockshear", {**os.environ, "PYTHONPATH": path}


def test_a_comment_in_the_engine_plans_nothing(workdir, package_copy):
    package, env = package_copy
    engine = package / "dem" / "engine.py"
    engine.write_text(engine.read_text().replace("\n\n", "\n\n# a comment\n", 1))
    assert planned_jobs(workdir, env=env) == {}


def test_a_template_edit_plans_the_specimens_and_everything_downstream(workdir, package_copy):
    package, env = package_copy
    templates = package / "protocol" / "data" / "clump_templates.yaml"
    templates.write_text(templates.read_text() + "\n# a fifth shape\nextra: [[0, 0, 0, 1]]\n")
    jobs = planned_jobs(workdir, env=env)
    assert simulations_and_aggregations(jobs) == {
        "specimen": 2,
        "campaign_run": 4,
        "calibration_run": 2,
        "aggregate_campaign": 1,
        "aggregate_calibration": 1,
    }
    assert SIMULATIONS <= set(jobs) and "fig03_stress_strain" in jobs and "export_vtk" in jobs


def test_a_smoothing_change_redraws_only_the_figures_compared_with_the_laboratory(workdir):
    write_config(workdir, lambda c: c.setdefault("analysis", {}).update(smoothing_records=7))
    jobs = planned_jobs(workdir)
    assert simulations_and_aggregations(jobs) == {}
    # the laboratory curves are smoothed too: the figures that compare with them redraw
    assert {"fig04_envelopes", "fig06_vertical_displacement", "fig11_stiffness_sweep"} <= set(jobs)
    untouched = {
        "fig03_stress_strain",
        "fig07_clump_templates",
        "fig08_specimen_in_box",
        "fig10_normal_stress",
        "fig13_post_shear_layers",
        "fig14_displacement_vectors",
        "fig15_force_chains",
        "export_vtk",
    }
    assert not untouched & set(jobs)
