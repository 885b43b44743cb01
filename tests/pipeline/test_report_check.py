"""The report warns when the results on disk were made with another config."""

import copy
import json
import re
from pathlib import Path

import numpy as np
import xarray as xr

from rockshear.pipeline import stages
from rockshear.pipeline.config import load_config
from rockshear.pipeline.report_check import dataset_mismatches, report_warning

SMALL = load_config(Path(__file__).resolve().parents[2] / "config" / "small.yaml")


def _write_campaign(root, config):
    """A campaign dataset as aggregate.gather labels it, for ``config``."""
    runs = stages.campaign_runs(config)
    coords = {
        dim: sorted({labels[dim] for labels, _ in runs})
        for dim in ("gradation", "normal_stress", "replicate")
    }
    shape = tuple(len(v) for v in coords.values())
    ds = xr.Dataset(
        {"peak_shear_stress": (tuple(coords), np.ones(shape))},
        coords=coords,
        attrs={"config": json.dumps(stages.shear_slice(config), sort_keys=True)},
    )
    path = root / stages.CAMPAIGN_DATASET
    path.parent.mkdir(parents=True)
    ds.to_netcdf(path)


def test_results_made_with_this_config_raise_no_warning(tmp_path):
    assert report_warning(SMALL, tmp_path) == ""  # nothing on disk yet
    _write_campaign(tmp_path, SMALL)
    assert dataset_mismatches(SMALL, tmp_path) == []


def test_other_stresses_and_other_test_settings_are_reported(tmp_path):
    _write_campaign(tmp_path, SMALL)
    other = copy.deepcopy(SMALL)
    other["test"]["normal_stresses_kpa"] = [25, 50, 100]
    other["test"]["shear_velocity"] = 0.5 * SMALL["test"]["shear_velocity"]
    found = dataset_mismatches(other, tmp_path)
    assert len(found) == 2
    assert "normal_stress [25.0, 50.0] on disk, [25.0, 50.0, 100.0] in the config" in found[0]
    assert "other test, contact or engine settings" in found[1]
    assert report_warning(other, tmp_path).startswith("The results on disk do not match")


def test_every_report_item_has_a_category_and_a_subcategory():
    rules = Path(__file__).resolve().parents[2] / "workflow" / "rules"
    blocks = []
    for path in sorted(rules.glob("*.smk")):
        text = path.read_text()
        for start in (m.end() for m in re.finditer(r"\breport\(", text)):
            depth, end = 1, start
            while depth:
                depth += {"(": 1, ")": -1}.get(text[end], 0)
                end += 1
            blocks.append((path.name, text[start:end]))
    assert len(blocks) >= 12
    for name, block in blocks:
        assert "category=" in block and "subcategory=" in block, (name, block)
    names = " ".join(block for _, block in blocks)
    assert "CAMPAIGN_DATASET" in names and "SELECTED_STIFFNESS" in names
