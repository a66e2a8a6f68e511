"""friction = 0: frictionless contact, the creep forces skipped (the vehicle's energy check,
validation/vehicle_energy)."""

from pathlib import Path

import numpy as np
import pytest

from exurail.errors import ExurailError
from exurail.mechanics.kalker import creep_coefficients
from exurail.mechanics.polach import polach_kernel
from exurail.modelfile import load_model

MODEL = Path(__file__).resolve().parents[1] / "models" / "manchester_vehicle"


def test_a_model_takes_friction_zero_and_refuses_a_negative_one():
    assert load_model(MODEL).set(["friction=0"])["friction"] == 0.0
    with pytest.raises(ExurailError, match="friction"):
        load_model(MODEL).set(["friction=-0.1"])


@pytest.mark.parametrize("creep", [(1e-3, 0.0, 0.0), (0.0, -2e-3, 0.5), (0.05, 0.05, 1.0)])
def test_zero_friction_gives_no_creep_force(creep):
    a, b = 6e-3, 4e-3
    c11, c22, c23 = creep_coefficients(a, b, 0.3)
    fx, fy, _mu = polach_kernel(*creep, 5e4, a, b, 0.0, 1.0, 0.0, 5.0, 8.1e10, c11, c22, c23,
                                1.0, 1.0)
    assert fx == 0.0 and fy == 0.0
    # and with friction the same creepages do give a force (the kernel is live)
    fx, fy, _mu = polach_kernel(*creep, 5e4, a, b, 0.4, 1.0, 0.0, 5.0, 8.1e10, c11, c22, c23,
                                1.0, 1.0)
    assert np.hypot(fx, fy) > 0.0
