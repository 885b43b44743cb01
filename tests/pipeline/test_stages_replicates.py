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
