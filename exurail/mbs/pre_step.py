"""The pre-step of single wheelsets and the time of the state a pre-step sees.

:func:`install_pre_step` installs one pre-step user function for the wheelsets of
:func:`exurail.mbs.wheelset.add_wheelset` / ``add_reference_wheelset`` (the element over N
wheelsets owns its own, :func:`exurail.mbs.contact.pre_step_hooks`); :func:`state_time` is the
time of the state it judges. Re-exported by :mod:`exurail.mbs.wheelset`.
"""

from __future__ import annotations

import exudyn as exu


def install_pre_step(mbs, contacts, extra=None):
    """One pre-step user function for all wheelsets (Exudyn has one per system).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    contacts : list of WheelsetContact
        every wheelset of ``mbs``
    extra : callable or None
        ``extra(mbs, t)``, called after them (for recording and progress); may return False to stop

    Returns
    -------
    callable
        the pre-step function installed
    """
    contacts = list(contacts)

    def pre_step(mbs_, t):
        for c in contacts:
            c.pre_step(mbs_, t)
        return True if extra is None else bool(extra(mbs_, t))
    mbs.SetPreStepUserFunction(pre_step)
    return pre_step


def state_time(mbs) -> float:
    """The time of the state a pre-step user function sees: the start of the coming step.

    Exudyn passes the pre-step the step's end time; a step it repeats with a smaller size calls
    the pre-step again from the same state with an earlier end time, so the previous call's
    time is not the state's time.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system

    Returns
    -------
    float
        time of the current state [s]
    """
    return float(mbs.systemData.GetTime(exu.ConfigurationType.StartOfStep))
