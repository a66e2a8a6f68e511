"""The track (rank 1, no Exudyn, no matplotlib): irregularities
(:mod:`~exurail.track.irregularities`; its parts: the ORE B176 spectra
:mod:`~exurail.track.spectra`, their realisations :mod:`~exurail.track.generator`, the
container, its CSV format and lookup :mod:`~exurail.track.irregularity_data`) and the track
design (tangent, transition, arc, cant; :mod:`~exurail.track.design`)."""
