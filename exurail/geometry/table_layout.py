"""The contact table's columns: the per-side columns of the primary and the second contact
point, the smooth (rigid roll and z) and quasi-elastic ones, the table's own columns and their
descriptions (:data:`TABLE_COLUMNS`), the order of the CSV (:data:`CSV_FIRST`), of the packed
table (:func:`packed_layout`) and of the compiled kernel's output (:func:`lut_output_keys`,
:data:`N_LUT_OUT`), and the jump threshold of the jump flags (:data:`JUMP_THRESHOLD`).

What the columns hold: :mod:`exurail.geometry.tables` and :mod:`exurail.geometry.two_point`.
"""

from __future__ import annotations

from .contact_search import COLUMNS


#: A contact point that moves more than this on the wheel between grid points is a jump [m].
JUMP_THRESHOLD = 1.0e-3
#: Per-side columns interpolated with jump handling (``{s}`` = left/right).
SIDE_COLUMNS = ("r_{s}_m", "delta_{s}_rad", "curv_wheel_{s}_1pm", "curv_rail_{s}_1pm",
                "ywheel_{s}_m", "yrail_{s}_m", "cy_{s}_m", "cz_{s}_m")
SMOOTH_COLUMNS = ("roll_rigid_rad", "z_rigid_m")
#: Per-side parts of the quasi-elastic correction of roll and z (they add up to
#: ``roll_rad - roll_rigid_rad`` and ``z_m - z_rigid_m``); interpolated at the side's relative
#: shift like the side columns, but without jump switching (they are continuous).
QE_COLUMNS = ("droll_qe_{s}_rad", "dz_qe_{s}_m")
#: Per-side columns of the second contact point, interpolated with their own jump flags; the
#: first eight correspond one to one to :data:`SIDE_COLUMNS`.
SECOND_COLUMNS = ("r2_{s}_m", "delta2_{s}_rad", "curv_wheel2_{s}_1pm", "curv_rail2_{s}_1pm",
                  "ywheel2_{s}_m", "yrail2_{s}_m", "cy2_{s}_m", "cz2_{s}_m", "g2_{s}_m",
                  "has2_{s}")
#: Normal gap stored where a wheel has no second contact point [m].
GAP2_NONE = 1.0
#: Descriptions of the table's own columns (beyond the contact search's).
TABLE_COLUMNS = {
    "jump_left": "1 where a contact jump lies between this y' and the next (left)",
    "jump_right": "the same, right",
    "jump2_left": "1 where the second left contact point jumps, appears or vanishes between "
                  "this y' and the next",
    "jump2_right": "the same, right",
    "has2_left": "1 where the left wheel has a second contact point (a second local gap "
                 "minimum); 0: the second-point columns copy the primary point, g2 = GAP2_NONE",
    "has2_right": "the same, right",
    "roll_rad": "wheelset roll angle about X, quasi-elastic in the two-point band at the nominal "
                "load (rigid elsewhere; see roll_rigid_rad)",
    "z_m": "axle centre height above the top-of-rail plane, quasi-elastic in the two-point band "
           "at the nominal load (rigid elsewhere; see z_rigid_m)",
    "roll_rigid_rad": "wheelset roll angle of the rigid contact search",
    "z_rigid_m": "axle centre height of the rigid contact search",
    "N1_left_N": "normal force of the left primary point at the nominal load (load sharing)",
    "N1_right_N": "the same, right",
    "N2_left_N": "normal force of the left second point at the nominal load (0: none or unloaded)",
    "N2_right_N": "the same, right",
    "qe_status": "status of the quasi-elastic correction (QE_STATUS in exurail.tables)",
    "droll_qe_left_rad": "part of the quasi-elastic roll correction attributed to the left "
                         "wheel (by the wheels' second-point loads)",
    "droll_qe_right_rad": "the same, right",
    "dz_qe_left_m": "part of the quasi-elastic z correction attributed to the left wheel",
    "dz_qe_right_m": "the same, right",
}
#: The columns the contact-table CSV begins with (the interface of ``exurail geometry``).
CSV_FIRST = ("y_m", "ga_m", "r_left_m", "r_right_m", "delta_left_rad", "delta_right_rad",
             "dr_m", "roll_rad", "z_m")


def packed_layout(side_columns=SIDE_COLUMNS, smooth_columns=SMOOTH_COLUMNS) -> list:
    """Column names of :meth:`ContactTable.packed`, in order.

    ``ns`` left and ``ns`` right side columns, the two smooth (rigid roll, z) columns,
    jump_left, jump_right, ``n2`` left and ``n2`` right second-point columns, jump2_left,
    jump2_right, then the four per-side quasi-elastic parts (droll_qe_left, dz_qe_left,
    droll_qe_right, dz_qe_right).

    Parameters
    ----------
    side_columns : tuple of str
        per-side column templates (``{s}`` for the side)
    smooth_columns : tuple of str
        the rigid roll and z columns

    Returns
    -------
    list of str
        column names
    """
    return ([c.format(s="left") for c in side_columns]
            + [c.format(s="right") for c in side_columns] + list(smooth_columns)
            + ["jump_left", "jump_right"]
            + [c.format(s="left") for c in SECOND_COLUMNS]
            + [c.format(s="right") for c in SECOND_COLUMNS] + ["jump2_left", "jump2_right"]
            + [c.format(s="left") for c in QE_COLUMNS] + [c.format(s="right") for c in QE_COLUMNS])


def lut_output_keys() -> list:
    """Names of :func:`lut_kernel`'s output vector, in order.

    Its length is :data:`N_LUT_OUT`; roll and z include the quasi-elastic correction.

    Returns
    -------
    list of str
        names (units in the names)
    """
    return ([c.format(s="left") for c in SIDE_COLUMNS]
            + [c.format(s="right") for c in SIDE_COLUMNS]
            + ["roll_rad", "z_m", "droll_dy", "dz_dy", "droll_dga", "dz_dga"]
            + [c.format(s="left") for c in SECOND_COLUMNS]
            + [c.format(s="right") for c in SECOND_COLUMNS])


#: Length of :func:`lut_kernel`'s output vector for the default table.
N_LUT_OUT = 2 * len(SIDE_COLUMNS) + 6 + 2 * len(SECOND_COLUMNS)


def _second_descriptions() -> dict:
    out = {}
    for nm in ("left", "right"):
        for c in SECOND_COLUMNS[:8]:
            key = c.format(s=nm)
            base = COLUMNS[c.replace("2", "").format(s=nm)]
            out[key] = (f"second contact point: {base} (table: the primary point's value where "
                        f"has2_{nm} = 0)")
        out[f"g2_{nm}_m"] = (f"normal gap at the second {nm} contact point, >= 0 (refined; "
                             f"GAP2_NONE = {GAP2_NONE} m where has2_{nm} = 0)")
    return out
