"""campaign.replicates as one number or one count per gradation."""

import pytest

from rockshear.pipeline import stages
from rockshear.pipeline.config import ConfigError, validate


def test_replicates_per_gradation_give_each_gradation_its_own_seeds():
    config = validate({"campaign": {"replicates": {"A": 2, "B": 3, "C": 5}}})
    runs = stages.campaign_runs(config)
    seeds = {
        g: sorted({lab["replicate"] for lab, _ in runs if lab["gradation"] == g}) for g in "ABC"
    }
    assert seeds == {"A": [1, 2], "B": [1, 2, 3], "C": [1, 2, 3, 4, 5]}
    assert len(runs) == (2 + 3 + 5) * len(config["test"]["normal_stresses_kpa"])
    assert len(stages.all_specimens(config)) == 10
    # the calibration (gradation C by default) uses C's count
    calibration = stages.calibration_runs(config)
    assert {lab["replicate"] for lab, _ in calibration} == {1, 2, 3, 4, 5}


def test_one_replicate_number_applies_to_every_gradation():
    config = validate({"campaign": {"replicates": 2}})
    assert len(stages.all_specimens(config)) == 6


def test_replicates_missing_a_campaign_gradation_are_refused_naming_it():
    with pytest.raises(
        ConfigError, match=r"campaign.replicates: no count for gradation\(s\) \['B'\]"
    ):
        validate({"campaign": {"replicates": {"A": 2, "C": 5}}})


def test_a_calibrated_density_makes_the_specimens_wait_for_the_preparation_calibration(
    tmp_path,
):
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(
        "specimen: {dry_density: calibrated}\ncampaign: {gradations: [C]}\n"
    )
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "specimens",
            "-n",
            "--quiet",
            "rules",
            "--snakefile",
            str(root / "Snakefile"),
            "--directory",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    plan = out.stdout + out.stderr
    assert "calibrate_preparation" in plan and "density_run" in plan


def test_calibration_replicates_set_the_sweep_seeds_and_the_specimens_cover_both():
    config = validate(
        {"campaign": {"replicates": {"A": 2, "B": 3, "C": 2}}, "calibration": {"replicates": 4}}
    )
    seeds = {lab["replicate"] for lab, _ in stages.calibration_runs(config)}
    assert seeds == {1, 2, 3, 4}
    c_specimens = [p for p in stages.all_specimens(config) if "/C/" in p]
    assert c_specimens == [stages.specimen_path("C", s) for s in (1, 2, 3, 4)]


def test_calibration_runs_at_the_campaign_stiffness_are_the_campaign_files():
    config = validate({"campaign": {"replicates": {"A": 1, "B": 1, "C": 3}}})
    shared = [
        (lab, path) for lab, path in stages.calibration_runs(config) if lab["stiffness"] == 1e8
    ]
    campaign = {path for _, path in stages.campaign_runs(config)}
    assert shared and all(path in campaign for _, path in shared)
    others = [p for lab, p in stages.calibration_runs(config) if lab["stiffness"] != 1e8]
    assert others and not set(others) & campaign
    # a seed the campaign does not run is a calibration run of its own
    more = validate({"campaign": {"replicates": 1}, "calibration": {"replicates": 2}})
    seed2 = [p for lab, p in stages.calibration_runs(more) if lab["replicate"] == 2]
    assert all(p.startswith("results/runs/calibration/") for p in seed2)


def test_no_run_is_shared_when_the_campaign_stiffness_is_calibrated_or_the_gradation_absent():
    for change in (
        {"campaign": {"stiffness": "calibrated"}},
        {"campaign": {"gradations": ["A", "B"]}},
    ):
        runs = stages.calibration_runs(validate(change))
        assert all(p.startswith("results/runs/calibration/") for _, p in runs), change
