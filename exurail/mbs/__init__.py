"""The Exudyn layer (rank 4, the only package that imports Exudyn): the wheelset adapter
(:mod:`~exurail.mbs.wheelset`), the contact element over N wheelsets
(:mod:`~exurail.mbs.contact`) and one simulation of the scenario (:mod:`~exurail.mbs.simulate`)."""
