"""The track (rank 1, no Exudyn, no matplotlib): irregularities
(:mod:`~exurail.track.irregularities`) and the track design (tangent, transition, arc, cant;
:mod:`~exurail.track.design`)."""
