"""Contact mechanics (rank 1, no Exudyn, no matplotlib): Hertz (:mod:`~exurail.mechanics.hertz`),
Kalker's coefficients (:mod:`~exurail.mechanics.kalker`), Polach's creep forces
(:mod:`~exurail.mechanics.polach`), creepages (:mod:`~exurail.mechanics.creepage`) and the
normal forces (:mod:`~exurail.mechanics.normal_force`)."""
