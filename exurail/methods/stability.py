"""Linear critical speed of a wheelset on lateral and yaw springs (issue 13, deliverable 1).

The quasi-linearised wheelset, coordinates ``q = (y, psi)``, state ``(y, psi, y_t, psi_t)``:

    M q_tt + (C/V + C_s + G) q_t + K q = 0

    M   = diag(m + I_x rho^2, I_z)
    C   = diag(2 f22 (1 + r0 rho), 2 f11 b0^2)                 (creep damping, / V)
    C_s = diag(c_y, c_psi)                                    (suspension dampers)
    G   = I_spin (V / r0) rho [[0, -1], [1, 0]]                 (gyroscopic, roll rate x spin)
    K   = [[k_y + k_g, -2 f22], [2 f11 b0 lambda / r0, k_psi]]

with, per wheel, Kalker's linear creep coefficients ``f11 = G a b C11``, ``f22 = G a b C22``
(the Hertz ellipses the contact method uses at y' = 0: its curvatures there, the load ``W``
(weight plus axle load) of the centred wheelset shared among its contact points as the
non-linear method shares it, ``W / (2 cos delta(0))`` per wheel with one point each, summed
over a wheel's points where the LUT has a loaded second point (:func:`centre_contact_points`;
review of 2026-12-16); :mod:`exurail.mechanics.hertz`, :mod:`exurail.mechanics.kalker`). The contact is linearised at an
amplitude ``A`` of the lateral motion (default 3 mm, EN 15302 / UIC 518 practice), each
non-linear function of the method's own geometry at ``ga = 0`` replaced by its describing
(first-harmonic) slope at that amplitude, never by its tangent at y' = 0:

* ``lambda = lambda_e(A)``: the equivalent conicity of the method's ``r_L - r_R`` (Klingel,
  :func:`exurail.geometry.conicity.equivalent_conicity`; a cone returns its lambda);
* ``k_g``: the gravitational stiffness, the harmonic slope of ``W dz/dy'`` (by virtual work the
  lateral resultant of the normal forces of a constrained method is ``-W dz/dy'``: the slope of
  the contact angles enters here);
* ``rho``: the harmonic slope of the wheelset roll ``roll(y')``. **The lateral-creepage roll-rate
  term**: the contact point lies ``r0`` below the axle, so the roll rate ``rho y_t`` adds
  ``r0 rho y_t / V`` to the lateral creepage; for a method that rolls the wheelset by
  ``sigma Delta r / (2 b0)`` (``rho = sigma lambda / b0``) this is issue 13's
  ``sigma r0 lambda / b0`` on the ``y_t / V`` term. It is linearised (``roll_rate=False`` drops
  it). The roll inertia ``I_x rho^2`` (the constrained roll follows y) and the gyroscopic
  coupling of that roll rate with the spin ``V / r0`` are kept; both vanish with ``rho``.

* the spin creepage, with Kalker's linear ``f23 = G (ab)^1.5 C23`` (``spin=False`` drops it):
  the lateral spin force ``-f23 (phi_L + phi_R)`` with ``phi = (omega . n) / V``, i.e. the cone
  spin ``sin(d_R)/r_R - sin(d_L)/r_L`` (its describing slope at A, a negative lateral stiffness
  where the contact angles grow outwards; zero at a contact angle of 0) and the yaw rate
  ``2 psi_t / V`` (about 0.1 % of the lateral force at 5 Hz and 48 m/s). exurail's Polach law
  (like Polach's) scales the spin force by ``|s_yC| / s_C``, which no linear model has, and
  applies no spin moment; neither is the spin moment (f33) here.

**Two contact points at y' = 0** (review of 2026-12-16; the LUT of new S1002 on 60E1 1/40 has a
second point at a gap of 8.5 um that carries 15.6 of 54.5 kN in the Manchester vehicle): the
creep coefficients f11, f22, f23 are summed over every loaded point (above); the other
quantities stay as they are, and why: ``k_g`` and ``rho`` are the describing slopes of the
table's z(y') and roll(y'), which in the LUT's two-point band are already the quasi-elastic
values of the shared load (virtual-work consistent, MODEL.md §12; at the table's nominal load);
``lambda_e`` is the equivalent conicity of the primary points' rolling-radius difference, the
quantity EN 15302 defines and the one the issue's numbers (0.177 at 3 mm) are; the cone spin is
that of the primary points. Measured once (Manchester vehicle load, points shared as here at each
y', radii and spins weighted by each point's f11 resp. f23): the weighted Delta r changes
lambda_e(3 mm) by -0.27 % for new S1002 (second points at |y'| <= 0.46 mm and from 4.6 mm) and
by +3.05 % for worn S1002 (whose centre has one point per wheel, so its f11, f22 are unchanged,
but which has second points at 2.5 <= |y'| <= 3.4 mm, where a 3 mm oscillation spends its
peaks); the spin slope by -0.32 % (new) and -5.2 % (worn).
Not done: a worn V_c with the weighted Delta r would lie about 1.5 % lower (V_c ~ lambda^-1/2).

Not linearised (small for the cases here): the tilt of the contact plane (cos delta0 >= 0.996
on the tread); the variation of the normal forces and ellipses during the oscillation (second
order); Polach's combined-creepage coefficient ``c_jj`` (which makes the simulated creep forces
non-linear even at small creepage: ``validation/critical_speed`` measures its effect on the
Exudyn runs).

The critical speed is where the real part of the least damped oscillatory eigenvalue (the
kinematic mode) crosses zero from below, found by ``brentq`` in the first bracket of a speed
scan (the scan only brackets; the root is refined to 1e-6 m/s). Without any lateral or yaw
restoring force (a free wheelset without gravitational stiffness) it is unstable at every speed:
the answer is 0 with a note.

The parts live in their own modules, named after what they compute, and are re-exported here,
so ``exurail.methods.stability.<name>`` keeps working for all of them: the model's matrices and
its large-creep closed form (:mod:`~exurail.methods.linear_wheelset`), the quasi-linearisation
of a contact method at an amplitude (:mod:`~exurail.methods.quasi_linear`), the eigen-analysis,
the critical-speed search and the root locus (:mod:`~exurail.methods.eigen_analysis`), and the
rigid bogie of MODEL.md §19 (:mod:`~exurail.methods.rigid_bogie`). This module is pure (numpy,
scipy).
"""

from __future__ import annotations

from .eigen_analysis import (CriticalSpeed, SecondOrderSystem, critical_speed, forward_speed,
                             root_locus)
from .linear_wheelset import (LinearWheelset, check_closed_form_inputs,
                              large_creep_critical_speed, wheelset_creep_matrices,
                              with_conicity)
from .quasi_linear import (CURVE_AMPLITUDES, DEFAULT_AMPLITUDE, centre_contact_points,
                           creep_coefficients_at_centre, describing_slope,
                           linear_model_of_method)
from .rigid_bogie import RigidBogie, rigid_bogie_large_creep_speed

__all__ = ["CURVE_AMPLITUDES", "DEFAULT_AMPLITUDE", "CriticalSpeed", "LinearWheelset",
           "RigidBogie", "SecondOrderSystem", "centre_contact_points",
           "creep_coefficients_at_centre", "critical_speed", "describing_slope", "forward_speed",
           "large_creep_critical_speed", "linear_model_of_method", "rigid_bogie_large_creep_speed",
           "root_locus", "with_conicity", "check_closed_form_inputs", "wheelset_creep_matrices"]
