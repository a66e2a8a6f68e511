"""The ``exurail`` command line (rank 6, the top): the parser and :func:`main`
(:mod:`~exurail.cli.parser`), the shared options (:mod:`~exurail.cli.options`) and one module
per command (``geometry``, ``conicity``, ``rig``, ``run``, ``compare``, ``sweep``)."""

from .parser import main

__all__ = ["main"]
