"""The contact methods (rank 2, no Exudyn, no matplotlib): the three with z and roll
constrained to the contact geometry (``lut``, ``expfit``, ``conicity``,
:mod:`~exurail.methods.constrained`), the online elastic reference
(:mod:`~exurail.methods.reference`), the compiled per-contact force kernels
(:mod:`~exurail.methods.contact_forces`) and the registry (:func:`make_method`,
:func:`method_spec`, :func:`method_names`, :mod:`~exurail.methods.registry`)."""

from .registry import MethodSpec, make_method, method_names, method_spec

__all__ = ["MethodSpec", "make_method", "method_names", "method_spec"]
