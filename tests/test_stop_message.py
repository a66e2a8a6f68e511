"""A run the solver stopped names its cause (``exurail.mbs.simulate.stop_message``): an error
raised inside a user function reaches ``SolveDynamic``'s caller as Exudyn's ``ModelError``,
whose own text ends with "; check your Python code! [...]"; the message must name the error
inside it (seen: the R 300 m reference vehicle run reported only "ModelError: ; check your
Python code!" for a ValueError of the curve's plan look-up)."""

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest

from exurail.errors import SimulationError
from exurail.mbs.simulate import stop_message


def _solve_raising(exc, where="force"):
    """A one-mass Exudyn system whose force user function (``where = "force"``) or pre-step
    user function (``"pre_step"``: the element's checks and the recorder run there) raises
    ``exc`` at t > 0.01 s; returns what ``SolveDynamic`` raised."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(eii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                               initialVelocities=[0.0]))

    def force(mbs_, t, i, q, q_t):
        if t > 0.01 and where == "force":
            raise exc
        return np.zeros(1)

    def pre_step(mbs_, t):
        if t > 0.01:
            raise exc
        return True

    mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[n], massMatrix=np.eye(1),
                                        stiffnessMatrix=np.eye(1), forceUserFunction=force))
    if where == "pre_step":
        mbs.SetPreStepUserFunction(pre_step)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = 0.05
    ss.timeIntegration.numberOfSteps = 50
    ss.timeIntegration.verboseMode = 0
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
    except Exception as e:                  # what the product's runs catch
        return e
    finally:
        exu.config.printToConsole = True
    pytest.fail("the user function's error did not stop the solve")


@pytest.mark.parametrize("where", ["force", "pre_step"])
def test_a_plain_error_in_a_user_function_is_named(where):
    e = _solve_raising(ValueError("station outside the plan grid (no extrapolation)"), where)
    msg = stop_message(e, 0.0123)
    assert msg.startswith("solver failure near t = 0.0123 s: ")
    assert "ValueError: station outside the plan grid (no extrapolation)" in msg, msg


@pytest.mark.parametrize("where", ["force", "pre_step"])
def test_an_exurail_error_in_a_user_function_is_reported_as_it_is(where):
    e = _solve_raising(SimulationError("the left wheel lifts off at t = 0.02 s"), where)
    assert stop_message(e, 0.02) == "the left wheel lifts off at t = 0.02 s"
