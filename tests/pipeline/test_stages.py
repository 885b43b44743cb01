"""Each stage's slice holds only what its output depends on, in one canonical form."""

import copy
import json
from pathlib import Path

from rockshear.pipeline import stages
from rockshear.pipeline.config import load_config

SMALL = load_config(Path(__file__).resolve().parents[2] / "config" / "small.yaml")


def _json(value):
    return json.dumps(value)  # key order included: canonical slices must match as text


def test_stress_list_and_checkpoint_interval_are_not_in_the_shear_slice():
    changed = copy.deepcopy(SMALL)
    changed["test"]["normal_stresses_kpa"].append(75)
    changed["test"]["checkpoint_minutes"] = 1.0
    assert _json(stages.shear_slice(changed)) == _json(stages.shear_slice(SMALL))


def test_a_test_setting_changes_the_shear_slice():
    changed = copy.deepcopy(SMALL)
    changed["test"]["shear_velocity"] *= 2
    assert stages.shear_slice(changed) != stages.shear_slice(SMALL)


def test_key_order_and_number_spelling_give_the_same_slices():
    changed = copy.deepcopy(SMALL)
    a = changed["gradations"]["A"]
    changed["gradations"]["A"] = {"d_max": a["d_max"], "d_min": a["d_min"]}
    changed["contact"]["stiffness"] = int(changed["contact"]["stiffness"])  # 1000000 vs 1e6
    changed["test"] = dict(reversed(list(changed["test"].items())))
    for gradation in ("A", "B"):
        assert _json(stages.specimen_slice(changed, gradation)) == _json(
            stages.specimen_slice(SMALL, gradation)
        )
    assert _json(stages.shear_slice(changed)) == _json(stages.shear_slice(SMALL))


def test_integer_keys_stay_integers_other_numbers_become_floats():
    part = stages.shear_slice(SMALL)
    assert isinstance(part["test"]["layer_count"], int)
    assert isinstance(part["contact"]["stiffness"], float)


def test_a_specimen_slice_holds_its_own_gradation_only():
    assert list(stages.specimen_slice(SMALL, "A")["gradation"]) == ["A"]
    changed = copy.deepcopy(SMALL)
    changed["gradations"]["B"]["d_max"] = 0.03
    assert stages.specimen_slice(changed, "A") == stages.specimen_slice(SMALL, "A")


def test_paths_and_labels_match_the_templates():
    assert stages.campaign_run_path("A", 25, 1) == "results/runs/campaign/A/25kPa/seed1.nc"
    assert stages.calibration_run_path(3e6, 50.0, 2) == (
        "results/runs/calibration/k3e6/50kPa/seed2.nc"
    )
    assert stages.log_path(stages.CALIBRATION_RUN, "calibration") == (
        "logs/calibration/k{stiffness}/{sigma}kPa/seed{seed}.log"
    )
    runs = stages.calibration_runs(SMALL)
    labels, path = runs[0]  # k = 1e6 is the campaign's stiffness: its A run is shared
    assert labels == {"stiffness": 1e6, "normal_stress": 25.0, "replicate": 1}
    assert path == "results/runs/campaign/A/25kPa/seed1.nc"
    labels, path = runs[2]
    assert labels == {"stiffness": 3e6, "normal_stress": 25.0, "replicate": 1}
    assert path == "results/runs/calibration/k3e6/25kPa/seed1.nc"
