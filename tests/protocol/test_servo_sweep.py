"""The servo holds the normal stress across the stiffness sweep (issue 15: at k = 1e8 a
10-step servo interval let the small box swing 0-75 kPa around 25 kPa)."""

import pytest

from rockshear.protocol.direct_shear import DirectShearTest
from rockshear.store import io
from tiny_campaign import tiny_config


class _Quiet:
    def update(self, *args):
        pass


@pytest.mark.slow  # about 1 min: three stiffnesses, 0.02 shear strain each
@pytest.mark.parametrize("stiffness", [1e7, 1e8, 1e9])
def test_servo_holds_25_kpa_on_the_small_box(tiny_specimen_file, stiffness):
    config = tiny_config(max_shear_strain=0.02, snapshot_strains=[], shear_velocity=0.05)
    test = DirectShearTest(io.read_specimen(tiny_specimen_file), config, 25e3, stiffness)
    test.consolidate(_Quiet())
    test.shear(_Quiet())
    q = test.quality()
    assert abs(q["normal_stress_error_mean"]) < 0.02, q
    assert q["normal_stress_error_sd"] < 0.10, q
    assert "normal stress" not in q["quality"]
