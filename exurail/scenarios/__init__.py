"""Scenarios (rank 5): the source study's run over profiles and methods
(:mod:`~exurail.scenarios.run`), and the ensemble comparison against the reference model with
the sweep over speed and amplitude (:mod:`~exurail.scenarios.compare`; its parts in
:mod:`~exurail.scenarios.ensemble`, :mod:`~exurail.scenarios.ensemble_stats`,
:mod:`~exurail.scenarios.findings`, :mod:`~exurail.scenarios.ensemble_report`,
:mod:`~exurail.scenarios.ensemble_figures` and :mod:`~exurail.scenarios.sweep`)."""
