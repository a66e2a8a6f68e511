"""The documentation the Exudyn user functions of the contact elements share.

Every contact element (:class:`~exurail.mbs.wheelset.WheelsetContact`,
:class:`~exurail.mbs.wheelset.ReferenceContact`, :class:`~exurail.mbs.contact.WheelRailContact`,
the curved-track elements of :mod:`exurail.mbs.curve`) hands Exudyn the same kinds of user
function: a force and its Jacobian (``ObjectGenericODE2``), a constraint and its Jacobian
(``ObjectConnectorCoordinateVector``), and a pre-step. Their signatures are Exudyn's, so their
parameters mean the same everywhere; :func:`exudyn_user_function` writes their ``Parameters``
section once, from the method's own signature, into its docstring. The method's docstring
keeps its summary, its description and its ``Returns`` (what differs between the elements);
``help()``, ``inspect.getdoc`` and the docstring checks see the whole rendered text.

:func:`stop_message` turns what a user function raised through ``SolveDynamic`` into the run's
stop message (every run path: the wheelset, the vehicle, the restrained wheelset).
"""

from __future__ import annotations

import inspect
import re

from ..errors import ExurailError

#: the user-function kinds and what their item number names
KINDS = {"force": "the object's item number", "jacobian": "the object's item number",
         "constraint": "the connector's item number", "pre_step": None}

#: the coordinates a kind is handed by default [m, rad]
_COORDINATES = {"force": "the element's coordinates (displacements) [m, rad]",
                "jacobian": "the element's coordinates (displacements; as :meth:`force`) "
                            "[m, rad]",
                "constraint": "the marked coordinates (reference + displacement) [m, rad]"}

#: per parameter of an Exudyn user function: its type and its meaning (``None``: per kind)
PARAMETERS = {
    "mbs": ("exudyn.MainSystem", "the system"),
    "t": ("float", "time [s]"),
    "itemNumber": ("int", None),
    "q": ("array_like", None),
    "q_t": ("array_like", "their rates [m/s, rad/s]"),
    "f_q": ("float", "factor of the stiffness part (d force / d q) [s^2] (Exudyn's "
                     "generalized-alpha: of the order of h^2)"),
    "f_qt": ("float", "factor of the damping part (d force / d q_t) [s]"),
    "velocityLevel": ("bool", "Exudyn's flag for a velocity-level constraint (position level "
                              "here)"),
}

_SECTION = re.compile(r"^[A-Z][A-Za-z ]+\n-{3,}$", re.M)


def parameters_section(func, kind: str, coordinates: str | None = None) -> str:
    """The numpydoc ``Parameters`` section of an Exudyn user function of kind ``kind``.

    Parameters
    ----------
    func : callable
        the user function (a method: ``self`` is left out)
    kind : str
        ``"force"``, ``"jacobian"``, ``"constraint"`` or ``"pre_step"``
    coordinates : str or None
        what ``q`` holds, with its units (None: the kind's default)

    Returns
    -------
    str
        the section, one entry per parameter of ``func``'s signature, in its order

    Raises
    ------
    ValueError
        for an unknown kind, or a parameter that is not one of :data:`PARAMETERS`
    """
    if kind not in KINDS:
        raise ValueError(f"exudyn_user_function: kind {kind!r}: expected one of "
                         f"{', '.join(KINDS)}")
    lines = ["Parameters", "----------"]
    for name in inspect.signature(func).parameters:
        if name == "self":
            continue
        if name not in PARAMETERS:
            raise ValueError(f"exudyn_user_function: {func.__qualname__} has a parameter "
                             f"{name!r} that is not an Exudyn user-function parameter "
                             f"({', '.join(PARAMETERS)}); document it in the docstring")
        typ, text = PARAMETERS[name]
        if name == "itemNumber":
            text = KINDS[kind]
        elif name == "q":
            text = coordinates or _COORDINATES[kind]
        lines += [f"{name} : {typ}", f"    {text}"]
    return "\n".join(lines)


def exudyn_user_function(kind: str, coordinates: str | None = None):
    """Decorator: insert the shared ``Parameters`` section into a user function's docstring.

    The section (:func:`parameters_section`) goes before the docstring's first numpydoc section
    (its ``Returns``), or at its end; a docstring with a ``Parameters`` section of its own is
    refused (one place per parameter's text).

    Parameters
    ----------
    kind : str
        ``"force"``, ``"jacobian"``, ``"constraint"`` or ``"pre_step"``
    coordinates : str or None
        what ``q`` holds, with its units (None: the kind's default)

    Returns
    -------
    callable
        the decorator; it returns the function itself, its ``__doc__`` completed

    Raises
    ------
    ValueError
        as :func:`parameters_section`, or for a docstring that has no summary or already has
        a ``Parameters`` section
    """
    def decorate(func):
        doc = inspect.cleandoc(func.__doc__ or "")
        if not doc:
            raise ValueError(f"exudyn_user_function: {func.__qualname__} has no docstring")
        if re.search(r"^Parameters\n-{3,}$", doc, re.M):
            raise ValueError(f"exudyn_user_function: {func.__qualname__} documents its "
                             "parameters itself")
        section = parameters_section(func, kind, coordinates)
        m = _SECTION.search(doc)
        if m is None:
            doc = f"{doc}\n\n{section}"
        else:
            doc = f"{doc[:m.start()].rstrip()}\n\n{section}\n\n{doc[m.start():]}"
        func.__doc__ = doc
        return func
    return decorate


def stop_message(exc: BaseException, t_last: float) -> str:
    """The message of a run the solver stopped.

    An :class:`~exurail.errors.ExurailError` raised inside a step (Exudyn wraps user-function
    errors, the cause kept) as it is; another error raised inside a user function (the cause
    Exudyn keeps) as ``solver failure near t = ... s: ModelError in a user function: <its
    type>: <its last line>``; any other failure as
    ``solver failure near t = ... s: <type>: <its last line>``.

    Parameters
    ----------
    exc : BaseException
        what ``SolveDynamic`` raised
    t_last : float
        the time of the last recorded row [s]

    Returns
    -------
    str
        the message
    """
    cause = exc.__cause__ if isinstance(exc.__cause__, ExurailError) else exc
    if isinstance(cause, ExurailError):
        return str(cause)
    if exc.__cause__ is not None:
        # another error inside a user function: Exudyn's ModelError text ends with "; check
        # your Python code! [...]", so name the error itself (type and message)
        inner = exc.__cause__
        return (f"solver failure near t = {t_last:.4f} s: {type(exc).__name__} in a user "
                f"function: {type(inner).__name__}: {_last_line(inner)}")
    return f"solver failure near t = {t_last:.4f} s: {type(exc).__name__}: {_last_line(exc)}"


def _last_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[-1] if text else ""
