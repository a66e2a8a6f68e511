"""The track (rank 1, no Exudyn, no matplotlib): irregularities
(:mod:`~exurail.track.irregularities`); the track design (tangent, transition, arc, cant) will
live here too."""
