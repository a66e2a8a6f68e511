"""Test rigs (rank 3): the contact rig, the forces of one wheelset for prescribed kinematics
(:mod:`~exurail.rigs.contact`); a suspension rig will live here."""
