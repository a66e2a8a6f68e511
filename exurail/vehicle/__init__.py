"""Descriptions of the vehicle's bodies and suspension elements (rank 2, data only, no
Exudyn): today the wheelset's mass and inertias (:mod:`~exurail.vehicle.wheelset`); bogie
frame, car body and suspension elements will live here."""
