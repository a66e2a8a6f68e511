"""What a vehicle run records and the columns of its CSV.

:func:`vehicle_columns` (the run CSV's columns, issue 11's contract, with the curve's
:data:`CURVE_COLUMNS` on a curved layout) and :func:`recorded_columns` (what
:func:`exurail.mbs.vehicle.simulate_vehicle` records per output row, with the per-wheel
quantities :data:`RAW_SIDE`). Re-exported by :mod:`exurail.mbs.vehicle`.
"""

from __future__ import annotations

#: the curve's columns of a vehicle run on a curved layout (issue 12; the single wheelset's
#: names and units, :func:`exurail.mbs.simulate._curve_columns`), at the car body's station
CURVE_COLUMNS = ("uncompensated_acc_mps2", "curvature_1pm", "cant_angle_rad")


def vehicle_columns(n_wheelsets: int = 4, curve: bool = False) -> list:
    """The run CSV's columns (issue 11's contract, then exurail's additions).

    ``t_s, x_m`` (the car body's station) and per wheelset i (1 the front) ``y_i_m`` (lateral
    displacement relative to the design centre line), ``aoa_i_rad`` (angle of attack: yaw
    relative to the track), ``Q_iL_N, Q_iR_N`` (vertical force on the rail, positive
    downward), ``Y_iL_N, Y_iR_N`` (lateral force on the rail, positive pushing the rail
    outward, away from the track centre; as the single wheelset's ``Q_left_N``, ``Y_left_N``,
    :data:`exurail.outputs.results.COLUMNS`), ``YQ_iL, YQ_iR`` (instantaneous Y/Q, NaN where
    Q <= 0), ``SumY_i_N`` (``Y_iL_N - Y_iR_N``, positive to the left), ``Tgamma_iL_N,
    Tgamma_iR_N`` (wear number of the main contact), ``nadal_iL, nadal_iR`` (Nadal's limit for
    the wheel's steepest loaded contact angle and the friction), ``dQQ0_iL, dQQ0_iR`` (wheel
    unloading ΔQ/Q0 against the static wheel load); then the car body's lateral and vertical
    acceleration at its centre of mass ``acc_y_cb_mps2, acc_z_cb_mps2`` [m/s^2] and its
    lateral and vertical displacement from the design position ``y_cb_m, z_cb_m`` [m]. On a
    curved layout (``curve``) then :data:`CURVE_COLUMNS` at the car body's station ``x_m``:
    ``uncompensated_acc_mps2`` (``V^2 kappa cos phi_t + g sin phi_t`` in the track plane,
    positive to the left, :meth:`exurail.track.design.TrackDesign.uncompensated_acceleration`)
    [m/s^2], ``curvature_1pm`` (positive to the left) [1/m], ``cant_angle_rad`` (the track's
    roll about +X) [rad].

    Parameters
    ----------
    n_wheelsets : int
        number of wheelsets
    curve : bool
        append the curve's columns

    Returns
    -------
    list of str
        the column names
    """
    cols = ["t_s", "x_m"]
    for i in range(1, n_wheelsets + 1):
        cols += [f"y_{i}_m", f"aoa_{i}_rad", f"Q_{i}L_N", f"Q_{i}R_N", f"Y_{i}L_N", f"Y_{i}R_N",
                 f"YQ_{i}L", f"YQ_{i}R", f"SumY_{i}_N", f"Tgamma_{i}L_N", f"Tgamma_{i}R_N",
                 f"nadal_{i}L", f"nadal_{i}R", f"dQQ0_{i}L", f"dQQ0_{i}R"]
    cols += ["acc_y_cb_mps2", "acc_z_cb_mps2", "y_cb_m", "z_cb_m"]
    return cols + list(CURVE_COLUMNS) if curve else cols


#: per wheel quantities recorded by :func:`~exurail.mbs.vehicle.simulate_vehicle` beyond the
#: CSV's kinematics and forces (inputs of the assessment columns): contact output key and
#: recorded name suffix
RAW_SIDE = (("N", "N_{w}_N"), ("fx", "fx_{w}_N"), ("fy", "fy_{w}_N"), ("creep_x", "creep_x_{w}"),
            ("creep_y", "creep_y_{w}"), ("delta", "delta_{w}_rad"), ("N2", "N2_{w}_N"),
            ("delta2", "delta2_{w}_rad"))


def recorded_columns(n_wheelsets: int = 4) -> list:
    """What :func:`~exurail.mbs.vehicle.simulate_vehicle` records per output row.

    ``t_s, x_m``, per wheelset
    ``y_i_m, aoa_i_rad, Q_iL_N, Q_iR_N, Y_iL_N, Y_iR_N`` and per wheel w (``1L`` ...) the main
    point's normal force, the creep forces [N], creepages [-], contact angles [rad] and
    second-point normal force [N] of
    :data:`RAW_SIDE`, then ``acc_y_cb_mps2, acc_z_cb_mps2`` (the car body's acceleration at
    its centre of mass [m/s^2]) and ``y_cb_m, z_cb_m`` (its displacement [m]).

    Parameters
    ----------
    n_wheelsets : int
        number of wheelsets

    Returns
    -------
    list of str
        the names
    """
    cols = ["t_s", "x_m"]
    for i in range(1, n_wheelsets + 1):
        cols += [f"y_{i}_m", f"aoa_{i}_rad", f"Q_{i}L_N", f"Q_{i}R_N", f"Y_{i}L_N", f"Y_{i}R_N"]
        for s in "LR":
            cols += [fmt.format(w=f"{i}{s}") for _k, fmt in RAW_SIDE]
    return cols + ["acc_y_cb_mps2", "acc_z_cb_mps2", "y_cb_m", "z_cb_m"]
