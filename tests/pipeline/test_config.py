"""The configuration: defaults from the schema, partial files merged, errors that name keys."""

from pathlib import Path

import pytest

from rockshear.pipeline.config import ConfigError, load_config, read_yaml, schema, validate

ROOT = Path(__file__).resolve().parents[2]


def test_the_study_config_loads_with_the_studys_values():
    config = load_config(ROOT / "config" / "config.yaml")
    assert config["gradations"]["C"] == {"d_min": 0.045, "d_max": 0.055}
    assert config["contact"]["stiffness"] == 1e8
    assert config["test"]["normal_stresses_kpa"] == [50, 100, 150, 200]


def test_a_partial_config_is_merged_over_the_defaults():
    config = validate(read_yaml("gradations: {A: {d_min: 0.02, d_max: 0.03}}"))
    assert config["gradations"]["A"] == {"d_min": 0.02, "d_max": 0.03}
    assert config["gradations"]["B"] == {"d_min": 0.035, "d_max": 0.045}  # default kept
    assert config["specimen"]["dry_density"] == 1500.0
    assert config["campaign"]["gradations"] == ["A", "B", "C"]


def test_exponents_without_sign_read_as_numbers():
    # YAML 1.1 would read 1.0e8 as a string; engineers write stiffnesses that way
    assert read_yaml("k: 1.0e8\nm: 5e7\nn: 0.6")["k"] == 1e8
    assert validate(read_yaml("contact: {stiffness: 5e7}"))["contact"]["stiffness"] == 5e7


@pytest.mark.parametrize(
    "text, names",
    [
        ("specimen: {distribution: lognormal}", ["specimen.distribution", "gaussian"]),
        ("contact: {stifness: 1}", ["contact", "stiffness"]),
        ("test: {normal_stresses_kpa: [-5]}", ["test.normal_stresses_kpa"]),
        ("campaign: {gradations: [D]}", ["campaign.gradations", "'D'"]),
        ("campaign: {stiffness: auto}", ["campaign.stiffness", "calibrated"]),
        ("gradations: {A: {d_min: 0.04, d_max: 0.03}}", ["gradations.A", "d_min"]),
        ("test: {max_shear_strain: 0.3}", ["test.max_shear_strain", "wing_length"]),
        ("figures: {snapshot_gradation: D}", ["figures.snapshot_gradation", "'A'"]),
        ("figures: {snapshot_normal_stress_kpa: 75}", ["figures.snapshot_normal_stress_kpa"]),
        ("analysis: {bootstrap_samples: 2}", ["analysis.bootstrap_samples"]),
    ],
)
def test_bad_values_fail_naming_the_key_and_what_is_allowed(text, names):
    with pytest.raises(ConfigError) as error:
        validate(read_yaml(text))
    for name in names:
        assert name in str(error.value)


def test_a_missing_config_file_is_named(tmp_path):
    with pytest.raises(ConfigError, match="--config: file not found"):
        load_config(tmp_path / "nope.yaml")


def test_each_caller_gets_a_schema_of_its_own():
    # the schema is parsed once per process; a caller that edits its copy (filling defaults,
    # say) must not change what the next caller reads
    first = schema()
    first["properties"]["engine"]["properties"].clear()
    first["added"] = True
    again = schema()
    assert "added" not in again
    assert "threads" in again["properties"]["engine"]["properties"]
