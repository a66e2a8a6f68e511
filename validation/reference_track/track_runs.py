"""Runs of the reference model on the moving-mass track (``reference_track = moving_mass``),
recording every solver step: the wheelset's and the track node's state and the contact outputs.
Shared by check_reference_track.py and the measurements of the README."""

from __future__ import annotations

import copy
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "reference_model"))
from flange_rigid import solve_recording_every_step, wheelset_kinetic_energy  # noqa: E402

#: built reference models by (profile, alpha, rails)
_MODELS: dict = {}


def run_every_step(profile="new", y0=0.0, distance=0.5, step=5e-4, alpha=0.5, friction=0.4,
                   speed=5.0, rails="moving_mass", track_damping=True, vz0=0.0,
                   liftoff_window=math.inf):
    """A reference run without irregularities, recorded at every solver step.

    Parameters
    ----------
    profile : str
        ``new`` or ``worn``
    y0 : float
        initial lateral position [m]
    distance, step, alpha, friction, speed : float
        run length [m], time step [s], Hunt-Crossley damping [s/m], friction [-], speed [m/s]
    rails : str
        ``rigid`` or ``moving_mass``
    track_damping : bool
        False: the track's pad, ballast and lateral dampers set to zero
    vz0 : float
        an initial vertical velocity of the wheelset added to the consistent start [m/s]
    liftoff_window : float
        the lift-off stop [s] (default off: these runs study the model's own answer)

    Returns
    -------
    dict
        ``t``, ``q`` (wheelset, 6), ``v``, ``qt`` (track node, 6; zeros on rigid rails), ``vt``,
        ``out``, ``extra``, ``message``, ``ref``, ``contact``, ``track``
    """
    import exudyn as exu

    from exurail.methods.contact_forces import N_OUT
    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    from exurail.vehicle.wheelset import WheelsetParameters
    from exurail.mbs.wheelset import ReferenceTrackContact, add_reference_wheelset

    model = load_model().set(["irregularities=none", f"distance_m={max(distance, 1.0)}",
                              f"reference_damping_spm={alpha}", f"reference_track={rails}"])
    key = (profile, alpha, rails)
    if key not in _MODELS:                  # profiles sampled once per case (seconds each)
        track = build_track(model, profile)
        _MODELS[key] = build_method("reference", track, model)
    ref = copy.copy(_MODELS[key])
    track = ref.track
    if not track_damping:
        ref.moving_track = dataclasses.replace(ref.moving_track, pad_c_nspm=0.0,
                                               ballast_c_nspm=0.0, lateral_c_nspm=0.0)
    irr = irregularities_for(model)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    c = add_reference_wheelset(mbs, ref, irr, speed, WheelsetParameters(), y0=y0,
                               friction=friction, liftoff_window=liftoff_window)
    # the flange's steepest point (exurail.mbs.wheelset.steepest_flange, a sweep of about 3 s
    # that the contact caches on its method object) depends on the profiles alone, which the
    # copy shares with the cached method: kept there, so the next copy does not repeat it
    if "_steepest_flange" in vars(ref):
        vars(_MODELS[key]).setdefault("_steepest_flange", ref._steepest_flange)
    if vz0:
        v0 = list(mbs.GetNodeParameter(c.node, "initialVelocities"))
        v0[2] += float(vz0)
        mbs.SetNodeParameter(c.node, "initialVelocities", v0)
    moving = isinstance(c, ReferenceTrackContact)
    coords, rates = exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t

    def state(mbs_):
        if moving:
            qt, vt = mbs_.GetNodeOutput(c.track_node, coords), mbs_.GetNodeOutput(c.track_node,
                                                                                   rates)
        else:
            qt, vt = np.zeros(6), np.zeros(6)
        return [mbs_.GetNodeOutput(c.node, coords), mbs_.GetNodeOutput(c.node, rates), qt, vt]

    a, message = solve_recording_every_step(mbs, c, distance, speed, step, state)
    return {"t": a[:, 0], "q": a[:, 1:7], "v": a[:, 7:13], "qt": a[:, 13:19], "vt": a[:, 19:25],
            "out": a[:, 25:25 + N_OUT], "extra": a[:, 25 + N_OUT:], "message": message,
            "ref": ref, "contact": c, "track": track}


def wheelset_energy(q, v, z_ref, mass=1813.0, inertia_roll=1120.0, inertia_spin=112.0,
                    gravity=9.81):
    """Kinetic energy (translation and the exact rotation of the axisymmetric body,
    validation/reference_model/flange_rigid.wheelset_kinetic_energy) plus ``m g z`` of recorded
    wheelset states (coordinates ``q``, rates ``v``: rows of x, y, z, roll, yaw, spin)."""
    return (wheelset_kinetic_energy(q, v, mass, inertia_roll, inertia_spin)
            + mass * gravity * (z_ref + q[:, 2]))
