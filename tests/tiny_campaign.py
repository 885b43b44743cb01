"""The miniature apparatus the protocol, geometry and VTK tests share (no tests here): a
0.10 m box of soft small clumps, one gradation T, one stress."""

import yaml

from rockshear.pipeline.config import validate

TINY = {
    "gradations": {"T": {"d_min": 0.018, "d_max": 0.024}},
    "specimen": {
        "box": {"length": 0.10, "width": 0.10, "height": 0.08, "wing_length": 0.012},
        # a box 4 diameters wide is loose along its walls: frictionless clumps jam near
        # porosity 0.445 there, so the miniature targets 0.453 instead of the study's 0.434
        "dry_density": 1450.0,
        "preparation_stress_kpa": 20.0,
    },
    "contact": {"stiffness": 1.0e6},
    "test": {
        "normal_stresses_kpa": [50],
        "max_shear_strain": 0.06,
        "snapshot_strains": [0.0, 0.015, 0.02, 0.06],
        "shear_velocity": 0.05,
        # a smoke-test speed (I = 3e-3): not held to the quasi-static bound
        "max_inertial_number": None,
        "output_interval_strain": 0.002,
    },
    "calibration": {"gradation": "T", "stiffnesses": [1.0e6]},
    "campaign": {"gradations": ["T"], "stiffness": 1.0e6},
}
NORMAL_STRESS_KPA = 50.0


def tiny_config(**test_overrides):
    config = validate(yaml.safe_load(yaml.safe_dump(TINY)))
    config["test"].update(test_overrides)
    return config
