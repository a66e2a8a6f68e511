"""The registry of the contact methods (issue 10, deliverable 2): one :class:`MethodSpec` per
method, the only place in the package that knows the methods by name.

Each specification says which class builds the method, whether the wheelset's z and roll are
*constrained* to the contact geometry (``lut``, ``expfit``, ``conicity``: ``z = z(y', ga)``,
``roll = roll(y', ga)``, MODEL.md §13) or left *free* (``reference``: the online elastic model),
which model-file keys (:data:`exurail.modelfile.SCHEMA`) it takes and the constructor option each
one feeds, its valid range (a static y' range and, once built, the method's own
``range_text()``) and its provenance. Code elsewhere asks the specification
(``method_spec(name).constrained``, :func:`spec_of`) instead of comparing names.

* :func:`make_method` builds a method by name with constructor options (a contract);
* :func:`build_method_from_model` builds it with the options its model keys give;
* :func:`method_spec`, :func:`method_names`, :func:`spec_of` read the registry.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..geometry.placement import WheelsetTrack
from .constrained import ConicityMethod, ExpFitMethod, LUTMethod
from .reference import ReferenceModel


@dataclass(frozen=True)
class ModelOption:
    """One model-file key of a method and the constructor option it feeds.

    Parameters
    ----------
    key : str
        the model-file key (SI unit in its name)
    option : str
        the constructor option of the method's class
    auto : bool
        the key's value may be ``"auto"``, passed as ``None`` (the method then computes the value
        itself, e.g. the equivalent conicity from its own contact search)
    """

    key: str
    option: str
    auto: bool = False


@dataclass(frozen=True)
class MethodSpec:
    """The contract of one contact method.

    Parameters
    ----------
    name : str
        the method's name (model files, ``--method``, result files)
    cls : type
        the class that builds it, ``cls(track, **options)``
    constrained : bool
        True if z and roll are constrained to the contact geometry (a geometry constraint with
        Lagrange multipliers), False if they are free coordinates (elastic contact)
    model_options : tuple of ModelOption
        the model-file keys the method takes, each with its constructor option
    y_range_m : tuple of float or None
        the static range of the wheelset's lateral position relative to the track centre line y'
        [m] over which the method is defined by construction (``None``: no table, the online
        search covers the sampled profiles)
    range_note : str
        that range in words
    provenance : str
        where the method is specified (MODEL.md section, the source study's method number)
    compliant_normal : bool
        True if the model key ``flange_compliance = hertz`` applies to it (a Hertz normal law on
        the gap coordinates of its z/roll rows, single wheelset on tangent track); every other
        method refuses the key (:func:`exurail.modelfile.refuse_flange_compliance`)
    """

    name: str
    cls: type
    constrained: bool
    model_options: tuple[ModelOption, ...]
    y_range_m: tuple[float, float] | None
    range_note: str
    provenance: str
    compliant_normal: bool = False

    @property
    def model_keys(self) -> tuple[str, ...]:
        """The model-file keys the method takes."""
        return tuple(o.key for o in self.model_options)

    def options_from_model(self, model) -> dict:
        """The constructor options the model's values give.

        Parameters
        ----------
        model : Model
            an :class:`exurail.modelfile.Model`, or anything with ``[key]`` and ``optional_float``

        Returns
        -------
        dict
            constructor option -> value (SI units; ``None`` for ``"auto"``)
        """
        return {o.option: model.optional_float(o.key) if o.auto else model[o.key]
                for o in self.model_options}

    def build(self, track: WheelsetTrack, **options):
        """The method on ``track`` with constructor ``options``.

        Parameters
        ----------
        track : WheelsetTrack
            profiles and their placement
        **options : object
            the class's constructor options

        Returns
        -------
        ContactMethod or ReferenceModel
            the built method
        """
        return self.cls(track, **options)

    def range_text(self, method=None) -> str:
        """The valid range in words.

        Parameters
        ----------
        method : object or None
            a built method: its own ``range_text()`` (e.g. the table's extent) if it has one

        Returns
        -------
        str
            the built method's range, else the static :attr:`range_note`
        """
        text = getattr(method, "range_text", None)
        return text() if callable(text) else self.range_note


#: the registered methods, in the order of the source study (methods 1-3) and the reference
_SPECS: dict[str, MethodSpec] = {s.name: s for s in (
    MethodSpec("lut", LUTMethod, True, (), (-0.015, 0.015),
               "table over y' = -15 ... 15 mm, ga = -10 ... 10 mm (default grid)",
               "MODEL.md §1 method 1 and §5 (offline contact search); source study method 1 "
               "(lookup tables)", compliant_normal=True),
    MethodSpec("expfit", ExpFitMethod, True, (), (-0.015, 0.015),
               "|y' -+ ga/2| within -15 ... 15 mm (held at the fit's values beyond its domain)",
               "MODEL.md §6 (Keck et al., Mechatronics 73, 2021); source study method 2 "
               "(exponential functions)", compliant_normal=True),
    MethodSpec("conicity", ConicityMethod, True,
               (ModelOption("conicity", "conicity", auto=True),
                ModelOption("contact_angle_rad", "contact_angle", auto=True),
                ModelOption("conicity_contact_angles", "contact_angles"),
                ModelOption("conicity_flange", "flange"),
                ModelOption("conicity_flange_stiffness_Npm", "flange_stiffness")),
               (-0.015, 0.015), "|y' -+ ga/2| within -15 ... 15 mm",
               "MODEL.md §7 and §14 (EN 15302 equivalent conicity); source study method 3 "
               "(constant conicity); flange spring after Cooperrider (1972) and True "
               "(k0 14.6 MN/m), dead band from exurail's contact search"),
    MethodSpec("reference", ReferenceModel, False,
               (ModelOption("reference_damping_spm", "alpha"),
                ModelOption("reference_track", "rails"),
                ModelOption("reference_max_flight_s", "max_flight")),
               None, "online contact search over the sampled wheel and rail profiles (no table)",
               "MODEL.md §13 (online elastic model); the stand-in for the source study's "
               "commercial reference"),
)}


def method_names() -> tuple[str, ...]:
    """The registered method names: ``lut``, ``expfit``, ``conicity``, ``reference``.

    Returns
    -------
    tuple of str
        the names, in the order of the source study (methods 1-3) and the reference
    """
    return tuple(_SPECS)


def method_spec(name: str) -> MethodSpec:
    """The specification of the method called ``name``.

    Parameters
    ----------
    name : str
        a registered name

    Returns
    -------
    MethodSpec
        its specification

    Raises
    ------
    InputError
        for an unknown name, listing the registered ones
    """
    try:
        return _SPECS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown contact method {name!r}; choose one of "
                         f"{', '.join(_SPECS)}") from None


def spec_of(method) -> MethodSpec:
    """The specification of a built method, by its class.

    A subclass of a registered class has the specification of that class.

    Parameters
    ----------
    method : object
        a built method

    Returns
    -------
    MethodSpec
        its specification

    Raises
    ------
    InputError
        for an unregistered object
    """
    for spec in _SPECS.values():
        if isinstance(method, spec.cls):
            return spec
    raise InputError(f"{type(method).__name__} is not a registered contact method "
                     f"({', '.join(_SPECS)}; exurail.methods.registry)")


def make_method(name: str, track: WheelsetTrack, **options):
    """A contact method by name, built on ``track``.

    Parameters
    ----------
    name : str
        ``lut``, ``expfit``, ``conicity`` or ``reference`` (the online elastic model,
        :class:`exurail.methods.reference.ReferenceModel`)
    track : WheelsetTrack
        profiles and their placement
    **options : object
        the class's constructor options (e.g. ``conicity`` [-], ``contact_angle`` [rad])

    Returns
    -------
    ContactMethod or ReferenceModel
        the method; ``.geometry(y, ga)`` gives its contact geometry
    """
    return method_spec(name).build(track, **options)


def build_method_from_model(name: str, track: WheelsetTrack, model):
    """The method called ``name`` on ``track`` with the options its model keys give.

    Parameters
    ----------
    name : str
        a registered name
    track : WheelsetTrack
        profiles and their placement
    model : Model
        an :class:`exurail.modelfile.Model` (:attr:`MethodSpec.model_options` are read from it)

    Returns
    -------
    ContactMethod or ReferenceModel
        the built method
    """
    spec = method_spec(name)
    return spec.build(track, **spec.options_from_model(model))
