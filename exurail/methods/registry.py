"""The registry of the contact methods: :func:`make_method` builds one by name (``lut``,
``expfit``, ``conicity`` from :mod:`exurail.methods.constrained`, ``reference`` from
:mod:`exurail.methods.reference`)."""

from __future__ import annotations

from ..errors import InputError
from .constrained import ConicityMethod, ExpFitMethod, LUTMethod
from ..geometry.placement import WheelsetTrack


def make_method(name: str, track: WheelsetTrack, **options):
    """A contact method by name: ``lut``, ``expfit``, ``conicity`` or ``reference`` (the
    online elastic model, :class:`exurail.methods.reference.ReferenceModel`)."""
    from .reference import ReferenceModel
    classes = {"lut": LUTMethod, "expfit": ExpFitMethod, "conicity": ConicityMethod,
               "reference": ReferenceModel}
    if name not in classes:
        raise InputError(f"unknown contact method '{name}'; choose one of "
                         f"{', '.join(classes)}")
    return classes[name](track, **options)
