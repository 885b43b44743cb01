"""The rule scripts are plain functions with a Snakemake edge: each defines ``main`` and
touches the ``snakemake`` object only under ``if "snakemake" in globals():``; one runs outside
Snakemake on a synthetic campaign with known peaks."""

import ast
import importlib.util
import io

import numpy as np
import pandas as pd
import pytest
from campaign_helpers import ROOT

from synthetic import campaign, softening_curve

SCRIPTS = sorted((ROOT / "workflow" / "scripts").glob("*.py"))


def _is_snakemake_edge(node):
    return (
        isinstance(node, ast.If)
        and isinstance(node.test, ast.Compare)
        and isinstance(node.test.left, ast.Constant)
        and node.test.left.value == "snakemake"
    )


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_a_script_has_a_main_and_touches_snakemake_only_at_its_edge(script):
    tree = ast.parse(script.read_text())
    assert any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in tree.body)
    edges = [n for n in tree.body if _is_snakemake_edge(n)]
    assert len(edges) == 1
    for node in tree.body:
        if node is not edges[0]:
            names = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
            assert "snakemake" not in names, f"{script.name}: line {node.lineno}"


def load_script(name):
    spec = importlib.util.spec_from_file_location(
        name, ROOT / "workflow" / "scripts" / f"{name}.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_strength_script_runs_outside_snakemake(tmp_path):
    """Peaks of 0.8 sigma_n at 2 % strain, residuals of 0.6 sigma_n: the table holds them, the
    apparent angle atan(0.8), and with exclude_failed the failed run is left out."""

    def tau(g, sn, r, x):
        return softening_curve(0.8 * sn * 1e3, 0.02, 0.6 * sn * 1e3)(g, sn, r, x)

    stresses = (50.0, 100.0, 200.0)
    dataset = campaign(tau, stresses=stresses)
    quality = np.full((1, 3, 1), "passed", dtype=object)
    quality[0, 2, 0] = "failed: servo error"
    dataset["quality"] = (("gradation", "normal_stress", "replicate"), quality)
    path = tmp_path / "campaign.nc"
    dataset.to_netcdf(path)
    options = {
        "analysis": {
            "smoothing_records": 1,
            "residual_strain_window": 0.02,
            "exclude_failed": False,
        },
        "box_width": 0.3,
    }
    strength = load_script("strength")
    table = strength.main(path, options, tmp_path / "strength.csv", stream=io.StringIO())
    written = pd.read_csv(tmp_path / "strength.csv")
    assert list(written["normal_stress_kpa"]) == list(stresses)
    assert written["peak_kpa"].to_numpy() == pytest.approx(0.8 * np.array(stresses))
    assert written["strain_at_peak"].to_numpy() == pytest.approx(0.02)
    # the residual: the mean of the straight fall over the last 2 % (13 % to 15 %)
    expected = np.mean([tau("A", 1.0, 1, x) for x in np.arange(0.13, 0.15001, 0.001)]) / 1e3
    assert written["residual_kpa"].to_numpy() == pytest.approx(
        expected * np.array(stresses), rel=1e-3
    )
    assert written["apparent_friction_angle_deg"].to_numpy() == pytest.approx(
        np.degrees(np.arctan(0.8))
    )
    assert list(table["quality"]) == ["passed", "passed", "failed: servo error"]
    options["analysis"]["exclude_failed"] = True
    kept = strength.main(path, options, tmp_path / "kept.csv", stream=io.StringIO())
    assert list(kept["normal_stress_kpa"]) == [50.0, 100.0]


def test_a_calibrated_specimen_takes_the_density_and_the_method_it_was_calibrated_with(
    tmp_path, monkeypatch
):
    """specimen.dry_density: calibrated reads both from the calibration's choice: a density
    found with friction reduction does not hold for frictionless radius expansion."""
    import yaml

    from rockshear.pipeline import stages
    from rockshear.pipeline.config import validate

    script = load_script("specimen")
    made = {}
    monkeypatch.setattr(
        script, "make_specimen", lambda config, *args, **kwargs: made.update(config=config)
    )
    config = validate({"specimen": {"dry_density": "calibrated", "method": "radius_expansion"}})
    choice = tmp_path / "preparation.yaml"
    choice.write_text(
        yaml.safe_dump({"calibrated": True, "dry_density": 1200.0, "method": "friction_reduction"})
    )
    script.main(stages.specimen_slice(config, "C"), "C", 1, tmp_path / "s.nc", None, str(choice))
    assert made["config"]["specimen"]["dry_density"] == 1200.0
    assert made["config"]["specimen"]["method"] == "friction_reduction"
    assert "calibrated" in made["config"]["specimen"]["density_source"]
