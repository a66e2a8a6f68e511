"""Reading and writing profile files: Simpack ``.prw``/``.prr``, MiniProf ``.ban``, CSV.

All files hold millimetres; every reader returns a :class:`~exurail.geometry.profiles.Profile` in metres
in exurail's convention (see :mod:`exurail.geometry.profiles`):

* Simpack: the header's processing is honoured in Simpack's order (shift, rotation, bounds,
  mirror, inversion, unit factor ``units.len.f``). Simpack's ``z`` points down: for a wheel it is
  the radius increase already, for a rail exurail's height is ``-z``.
* MiniProf ``.ban`` (rail): ``X`` positive towards the gauge face, ``Y`` positive down, so
  ``y = -X`` and ``z = -Y``.
* CSV: a header line ``y_mm,z_mm`` (``#`` comment lines allowed before it), then one point per
  line, already in exurail's convention.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from ..errors import ProfileError
from .profile_checks import RAIL, WHEEL
from .profile_spline import Profile
from .rail_profiles import uic60
from .wheel_profiles import s1002, s1002_worn

#: Built-in profiles by the names the command line accepts.
BUILTIN = {"s1002": (WHEEL, s1002), "s1002-worn": (WHEEL, s1002_worn), "uic60": (RAIL, uic60),
           "60e1": (RAIL, uic60)}

_NUM = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")


def load_profile(spec: str, kind: str, smoothing: float | None = None) -> Profile:
    """A built-in profile by name (``s1002``, ``s1002-worn``, ``uic60``) or a file by path.

    Parameters
    ----------
    spec : str
        a built-in name or a file path (.prw, .prr, .ban, .csv)
    kind : str
        ``"wheel"`` or ``"rail"``
    smoothing : float or None
        ``None``: interpolating spline; a number: smoothing-spline penalty [m^3] (0: chosen by
        cross-validation)

    Returns
    -------
    Profile
        the profile in exurail's convention (SI units)
    """
    key = str(spec).strip().lower()
    if key in BUILTIN:
        bkind, make = BUILTIN[key]
        if bkind != kind:
            raise ProfileError(f"'{spec}' is a {bkind} profile but was given as the {kind}")
        prof = make()
        return prof if smoothing is None else prof.smoothed(smoothing)
    return read_profile(spec, kind, smoothing=smoothing)


def read_profile(path, kind: str, smoothing: float | None = None, origin: str = "file",
                 flange_back_distance: float = 0.070) -> Profile:
    """Read a profile file; the format follows the extension (.prw, .prr, .ban, .csv).

    Millimetres in the file are converted to metres; Simpack headers (units, shift, rotate,
    bounds, mirror, inversion) are honoured.

    Parameters
    ----------
    path : str or path-like
        the file
    kind : str
        ``"wheel"`` or ``"rail"``
    smoothing : float or None
        ``None``: interpolating spline; a number: smoothing-spline penalty [m^3] (0: chosen by
        cross-validation)
    origin : str
        ``"file"`` keeps the file's lateral origin; ``"flange-back"`` (wheels) re-origins a file
        whose lateral origin is not the taping line: the flange-side end of the points is put
        ``flange_back_distance`` from the taping line and the radius increase is referred to it
    flange_back_distance : float
        distance of the taping line from the flange back [m] (EN 13715: 70 mm)

    Returns
    -------
    Profile
        the profile (wheel: ``y`` from the taping line, negative towards the flange, ``z`` the
        radius increase; rail: ``y`` from the head centre, negative towards the gauge side, ``z`` up)

    Raises
    ------
    ProfileError
        naming the file, line and value for unreadable or inconsistent data
    """
    p = Path(path)
    if not p.exists():
        raise ProfileError(f"{p}: no such profile file (expected a path or one of "
                           f"{', '.join(sorted(BUILTIN))})")
    if not p.is_file():
        raise ProfileError(f"{p}: not a file")
    try:
        text = p.read_text(encoding="utf-8", errors="strict")
    except UnicodeDecodeError:
        try:
            text = p.read_text(encoding="latin-1")
        except Exception as exc:  # pragma: no cover - latin-1 decodes anything
            raise ProfileError(f"{p}: cannot be read as text ({exc})") from None
        if "\x00" in text:
            raise ProfileError(f"{p}: is a binary file, not a profile (Simpack .prw/.prr, "
                               "MiniProf .ban or CSV expected)")
    ctrl = re.search(r"[\x00-\x08\x0e-\x1a\x1c-\x1f\x7f]", text)
    if ctrl:
        lineno = text.count("\n", 0, ctrl.start()) + 1
        raise ProfileError(f"{p}: line {lineno}: control character {ctrl.group()!r} — a binary or "
                           "corrupted file, not a profile (Simpack .prw/.prr, MiniProf .ban or "
                           "CSV text expected)")
    if not text.strip():
        raise ProfileError(f"{p}: the file is empty; a profile with at least 10 points was expected")
    ext = p.suffix.lower()
    if ext in (".prw", ".prr"):
        y, z, lines, ftype, comment = _parse_simpack(text, p)
        want = 1 if kind == WHEEL else 0
        if ftype is not None and ftype != want:
            got = "wheel" if ftype == 1 else "rail"
            raise ProfileError(f"{p}: the header says this is a {got} profile (type = {ftype}) "
                               f"but it was given as the {kind}")
        if kind == RAIL:
            z = -z
        name = comment or p.stem
    elif ext == ".ban":
        if kind != RAIL:
            raise ProfileError(f"{p}: MiniProf .ban files hold rail profiles, not a {kind}")
        x, yy, lines = _parse_ban(text, p)
        y, z = -x, -yy
        name = p.stem
    elif ext in (".csv", ".txt"):
        y, z, lines = _parse_csv(text, p)
        name = p.stem
    else:
        raise ProfileError(f"{p}: unknown profile format '{ext}' (expected .prw, .prr, .ban or .csv)")
    if origin == "flange-back" and kind == WHEEL:
        order = np.argsort(y)
        y = y - (float(y[order[0]]) + flange_back_distance)
        z = z - float(np.interp(0.0, y[order], z[order]))
    elif origin != "file":
        raise ProfileError(f"{p}: origin must be 'file' or 'flange-back' (wheels), got {origin!r}")
    y, z, lines = _drop_repeated_points(y, z, lines)
    prof = Profile(kind, y, z, name=name, source=str(p), smoothing=smoothing, line_numbers=lines)
    _check_plausible(prof, p)
    return prof


#: Flange heights a wheel profile may have [m] (S1002: 28 mm; worn wheels grow to about 36 mm).
FLANGE_HEIGHT_RANGE = (0.010, 0.060)
#: Smallest lateral extent of the part of a profile that can carry contact [m].
MIN_CONTACT_WIDTH = 0.015


def _drop_repeated_points(y, z, lines):
    """Drop points that repeat the previous one exactly (a measuring system's double sample)."""
    y, z = np.asarray(y, dtype=float), np.asarray(z, dtype=float)
    if y.size < 2:
        return y, z, lines
    keep = np.concatenate([[True], (np.diff(y) != 0) | (np.diff(z) != 0)])
    return y[keep], z[keep], np.asarray(lines)[keep]


def _check_plausible(prof: Profile, path) -> None:
    """Refuse a profile that was read but cannot be what the file claims: a wheel whose flange
    is missing or higher than any railway wheel's, a contact part narrower than a wheel tread or
    a rail head (units or columns confused)."""
    width = prof.y_max - prof.y_min
    if width < MIN_CONTACT_WIDTH:
        raise ProfileError(
            f"{path}: only {width * 1e3:.2f} mm of the {prof.kind} profile (y = "
            f"{prof.y_min * 1e3:.2f} ... {prof.y_max * 1e3:.2f} mm) can carry contact, at least "
            f"{MIN_CONTACT_WIDTH * 1e3:.0f} mm expected; check the units (millimetres), the "
            "column order (y, then z) and the point order")
    if prof.kind == WHEEL:
        prof.require_flange(FLANGE_HEIGHT_RANGE[0])
        fh = prof.flange_height()
        if fh > FLANGE_HEIGHT_RANGE[1]:
            raise ProfileError(
                f"{path}: the wheel's flange rises {fh * 1e3:.1f} mm above the taping line "
                f"({FLANGE_HEIGHT_RANGE[0] * 1e3:.0f} to {FLANGE_HEIGHT_RANGE[1] * 1e3:.0f} mm "
                "expected; S1002: 28 mm); check the units, the column order (y, then z) and the "
                "sign of z (radius increase, positive on the flange)")


# -------------------------------------------------------------------------------------------
def _strip_comment(line: str) -> str:
    """Remove a Simpack ``!`` comment that is not inside quotes."""
    out, quote = [], False
    for ch in line:
        if ch == "'":
            quote = not quote
        elif ch == "!" and not quote:
            break
        out.append(ch)
    return "".join(out).strip()


def _number(tok: str, path, lineno: int, what: str) -> float:
    t = tok.strip()
    if not _NUM.match(t):
        raise ProfileError(f"{path}: line {lineno}: {what} '{tok}' is not a number "
                           "(a decimal number in millimetres was expected)")
    return float(t.replace("d", "e").replace("D", "e"))


def _parse_simpack(text: str, path):
    """Points of a Simpack profile, processed as the header says, in metres."""
    params: dict[str, str] = {}
    pts, lines = [], []
    in_points = False
    saw_begin = saw_end = False
    section = ""
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw)
        if not line:
            continue
        low = line.lower()
        if low.startswith("header.begin"):
            section = "header."
            continue
        if low.startswith("header.end"):
            section = ""
            continue
        if low.startswith("point.begin"):
            in_points, saw_begin = True, True
            continue
        if low.startswith("point.end"):
            in_points, saw_end = False, True
            continue
        if in_points:
            toks = line.replace(",", " ").split()
            if len(toks) < 2 or len(toks) > 3:
                raise ProfileError(f"{path}: line {lineno}: expected 'y z [weight]' in the point "
                                   f"list, found '{raw.strip()}'")
            pts.append((_number(toks[0], path, lineno, "y"), _number(toks[1], path, lineno, "z")))
            lines.append(lineno)
            continue
        if "=" in line:
            k, v = line.split("=", 1)
            params[section + k.strip().lower()] = v.strip().strip("'")
    if not saw_begin:
        raise ProfileError(f"{path}: not a Simpack profile (no 'point.begin' block); a Simpack "
                           ".prw/.prr file, MiniProf .ban or CSV with header y_mm,z_mm was expected")
    if not saw_end:
        raise ProfileError(f"{path}: the file is truncated: 'point.begin' has no 'point.end'")
    if not pts:
        raise ProfileError(f"{path}: the point list is empty")

    def par(key, default):
        if key not in params:
            return default
        try:
            return float(params[key])
        except ValueError:
            raise ProfileError(f"{path}: header value {key} = '{params[key]}' is not a number") from None

    arr = np.array(pts, dtype=float)
    y, z = arr[:, 0].copy(), arr[:, 1].copy()
    y += par("shift.y", 0.0)
    z += par("shift.z", 0.0)
    rot = par("rotate", 0.0) / par("units.ang.f", 1.0)
    if rot != 0.0:
        c, s = math.cos(rot), math.sin(rot)
        y, z = c * y - s * z, s * y + c * z
    ymin, ymax = par("bound.y.min", 1.0), par("bound.y.max", 0.0)
    zmin, zmax = par("bound.z.min", 1.0), par("bound.z.max", 0.0)
    keep = np.ones(y.size, dtype=bool)
    if ymin < ymax:
        keep &= (y >= ymin) & (y <= ymax)
    if zmin < zmax:
        keep &= (z >= zmin) & (z <= zmax)
    y, z, lines = y[keep], z[keep], np.asarray(lines)[keep]
    if par("mirror.y", 0) == 1:
        y = -y
    if par("mirror.z", 0) == 1:
        z = -z
    if par("inversion", 0) == 1:
        y, z, lines = y[::-1], z[::-1], lines[::-1]
    factor = par("units.len.f", 1000.0)
    if factor <= 0:
        raise ProfileError(f"{path}: units.len.f = {factor} must be positive (1000 for mm)")
    ftype = params.get("header.type")
    try:
        ftype = int(float(ftype)) if ftype is not None else None
    except ValueError:
        ftype = None
    return y / factor, z / factor, lines, ftype, params.get("comment", "")


def _parse_ban(text: str, path):
    """X, Y [m] of a MiniProf .ban rail file (``Key=Value`` header, then ``X Y`` lines, some
    prefixed by a quote character)."""
    pts, lines = [], []
    saw_header = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip().lstrip('"').strip()
        if not line:
            continue
        if "=" in line:
            saw_header = True
            continue
        toks = line.replace(",", " ").split()
        if len(toks) < 2:
            raise ProfileError(f"{path}: line {lineno}: expected 'X Y' in mm, found '{raw.strip()}'")
        pts.append((_number(toks[0], path, lineno, "X"), _number(toks[1], path, lineno, "Y")))
        lines.append(lineno)
    if not saw_header:
        raise ProfileError(f"{path}: not a MiniProf profile (no 'Key=Value' header lines)")
    if not pts:
        raise ProfileError(f"{path}: no profile points after the header (file truncated?)")
    arr = np.array(pts) * 1e-3
    return arr[:, 0], arr[:, 1], np.asarray(lines)


def _parse_csv(text: str, path):
    """y, z [m] of a profile CSV with header ``y_mm,z_mm`` (or ``y_m,z_m``)."""
    rows = [(n, l.strip()) for n, l in enumerate(text.splitlines(), start=1)]
    rows = [(n, l) for n, l in rows if l and not l.startswith("#")]
    if not rows:
        raise ProfileError(f"{path}: no header and no points (only comments)")
    n0, head = rows[0]
    cols = [c.strip().lower() for c in head.split(",")]
    if cols[:2] == ["y_mm", "z_mm"]:
        scale = 1e-3
    elif cols[:2] == ["y_m", "z_m"]:
        scale = 1.0
    else:
        raise ProfileError(f"{path}: line {n0}: not a profile CSV: the header must be 'y_mm,z_mm' "
                           f"(lateral, height in millimetres), found '{head[:60]}'")
    ys, zs, lines = [], [], []
    for n, l in rows[1:]:
        toks = l.split(",")
        if len(toks) < 2:
            raise ProfileError(f"{path}: line {n}: expected two comma-separated numbers, found '{l}'")
        y = _number(toks[0], path, n, "y")
        z = _number(toks[1], path, n, "z")
        ys.append(y)
        zs.append(z)
        lines.append(n)
    return np.array(ys) * scale, np.array(zs) * scale, np.asarray(lines)


def write_profile_csv(profile: Profile, path) -> Path:
    """Write the profile's points as CSV (header ``y_mm,z_mm``), atomically.

    Parameters
    ----------
    profile : Profile
        the profile to write (converted to millimetres)
    path : str or path-like
        the output file

    Returns
    -------
    pathlib.Path
        the file written
    """
    body = "y_mm,z_mm\n" + "".join(f"{y * 1e3:.6f},{z * 1e3:.6f}\n"
                                    for y, z in zip(profile.y, profile.z))
    return atomic_write_text(path, body)


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename (never half-written).

    Parameters
    ----------
    path : str or path-like
        the output file
    text : str
        its contents

    Returns
    -------
    pathlib.Path
        the file written
    """
    p = Path(path)
    tmp = p.with_name(f".{p.name}.tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, p)
    return p
