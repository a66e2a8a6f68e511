"""Wheel and rail profiles: the analytic S1002 and 60E1 (UIC60), a synthetic worn S1002, and the
:class:`Profile` object that smooths sampled points and gives slope and curvature.

Conventions (SI units, metres):

* **Wheel** profile: ``y`` lateral from the taping line (nominal running circle), negative
  towards the flange (flange back at ``y = -0.070`` for S1002); ``z`` the radius increase over the
  taping-line radius (the flange has ``z > 0``).
* **Rail** profile: ``y`` lateral from the head centre, negative towards the gauge side; ``z`` the
  height, positive up, top of rail at 0.

Curvature is ``-z'' / (1 + z'^2)^(3/2)`` for both kinds, so that it is **positive where the
surface is convex towards the other body** (rail crown, barrel-shaped tread) and negative where it
is concave (the wheel's flange root).

The parts live in their own modules and are re-exported here, so
``exurail.geometry.profiles.<name>`` keeps working for all of them: the :class:`Profile` object
(:mod:`~exurail.geometry.profile_spline`), the checks of sampled points
(:mod:`~exurail.geometry.profile_checks`: :data:`WHEEL`, :data:`RAIL`,
:data:`MAX_CONTACT_SLOPE`), the wheel profiles (:mod:`~exurail.geometry.wheel_profiles`: S1002,
worn S1002, cone, flange figures) and the rail profiles (:mod:`~exurail.geometry.rail_profiles`:
60E1, circular arc).
"""

from __future__ import annotations

from .profile_checks import MAX_CONTACT_SLOPE, RAIL, WHEEL
from .profile_spline import Profile
from .rail_profiles import circular_rail, uic60, uic60_construction, uic60_depth_mm
from .wheel_profiles import (S1002_BREAKPOINTS_MM, WORN_S1002, conical_wheel, s1002,
                             s1002_function_mm, s1002_shape_figures, s1002_worn,
                             worn_s1002_function)

__all__ = ["MAX_CONTACT_SLOPE", "RAIL", "S1002_BREAKPOINTS_MM", "WHEEL", "WORN_S1002", "Profile",
           "circular_rail", "conical_wheel", "s1002", "s1002_function_mm", "s1002_shape_figures",
           "s1002_worn", "uic60", "uic60_construction", "uic60_depth_mm",
           "worn_s1002_function"]
