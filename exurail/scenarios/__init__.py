"""Scenarios (rank 5): the source study's run over profiles and methods
(:mod:`~exurail.scenarios.run`), and the ensemble comparison against the reference model with
the sweep over speed and amplitude (:mod:`~exurail.scenarios.compare`)."""
