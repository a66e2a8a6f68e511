"""Fuzz tests of the input readers: mutated profile files (Simpack .prw/.prr, MiniProf .ban,
CSV) and model files. Every file is either accepted with a plausible result or refused with an
ExurailError that names the file; no other exception ever. Deterministic: mutation i uses
``numpy.random.default_rng(i)``."""

import math
import re
from pathlib import Path
from collections import Counter

import numpy as np
import pytest

from exurail.errors import ExurailError
from exurail.modelfile import SCHEMA, load_model
from exurail.geometry.readers import read_profile, write_profile_csv
from exurail.geometry.profiles import WHEEL, s1002, uic60

N_PROFILE_FILES = 1200
N_MODEL_FILES = 240
_NUMLINE = re.compile(r'^\s*"?\s*[-+0-9.eEdD]+([\s,]+[-+0-9.eEdD]+){1,2}\s*$')


def _bases(data_dir, tmp):
    wheel_csv = write_profile_csv(s1002(), tmp / "s1002.csv")
    rail_csv = write_profile_csv(uic60(), tmp / "uic60.csv")
    return [(data_dir / "MBench_S1002_v3.prw", "wheel", "file"),
            (data_dir / "MBench_UIC60_v3.prr", "rail", "file"),
            (data_dir / "MBench_UIC60_v3.ban", "rail", "file"),
            (data_dir / "worn_high_mileage.prw", "wheel", "flange-back"),
            (wheel_csv, "wheel", "file"), (rail_csv, "rail", "file")]


def _point_lines(lines):
    return [i for i, ln in enumerate(lines) if _NUMLINE.match(ln)]


def _sep(line):
    return "," if "," in line else " "


def _tokens(line):
    lead = '"' if line.strip().startswith('"') else ""
    return lead, line.strip().lstrip('"').replace(",", " ").split()


def _set_tokens(line, lead, toks):
    return lead + _sep(line).join(toks)


# -- mutations: (lines, rng) -> lines or bytes ---------------------------------------------
def m_truncate(lines, rng):
    text = "\n".join(lines)
    return text[: int(rng.integers(0, len(text)))]


def m_nan(lines, rng):
    pts = _point_lines(lines)
    for i in rng.choice(pts, size=min(len(pts), int(rng.integers(1, 4))), replace=False):
        lead, t = _tokens(lines[i])
        t[int(rng.integers(0, 2))] = str(rng.choice(["nan", "NaN", "inf", "-inf", "1e400"]))
        lines[i] = _set_tokens(lines[i], lead, t)
    return lines


def m_text(lines, rng):
    pts = _point_lines(lines)
    i = int(rng.choice(pts))
    junk = str(rng.choice(["abc", "1.2.3", "--5", "12mm", "", "1,5", "0x1F", "#", "y_mm,z_mm"]))
    if rng.random() < 0.5:
        lead, t = _tokens(lines[i])
        t[int(rng.integers(0, 2))] = junk
        lines[i] = _set_tokens(lines[i], lead, t)
    else:
        lines.insert(i, junk + " some words here")
    return lines


def m_swap_columns(lines, rng):
    for i in _point_lines(lines):
        lead, t = _tokens(lines[i])
        t[0], t[1] = t[1], t[0]
        lines[i] = _set_tokens(lines[i], lead, t)
    return lines


def m_duplicate_column(lines, rng):
    k = int(rng.integers(0, 2))
    for i in _point_lines(lines):
        lead, t = _tokens(lines[i])
        t[1 - k] = t[k]
        lines[i] = _set_tokens(lines[i], lead, t)
    return lines


def _scale(lines, factor, which=(0, 1)):
    for i in _point_lines(lines):
        lead, t = _tokens(lines[i])
        for k in which:
            t[k] = repr(float(t[k].replace("d", "e").replace("D", "e")) * factor)
        lines[i] = _set_tokens(lines[i], lead, t)
    return lines


def m_mm_as_m(lines, rng):           # numbers in metres where millimetres are expected
    which = [(0, 1), (0,), (1,)][int(rng.integers(0, 3))]
    return _scale(lines, 1e-3, which)


def m_m_as_mm(lines, rng):           # numbers in micrometres / mm read as m (x1000)
    which = [(0, 1), (0,), (1,)][int(rng.integers(0, 3))]
    return _scale(lines, 1e3, which)


def m_header_units(lines, rng):      # the unit header or CSV header lies about the units
    for i, ln in enumerate(lines):
        if "units.len.f" in ln:
            lines[i] = "  units.len.f = " + str(rng.choice(["1", "1e6", "0", "-1000", "abc"]))
            return lines
        if ln.strip().lower().startswith("y_mm"):
            lines[i] = str(rng.choice(["y_m,z_m", "z_mm,y_mm", "y,z", "y_mm"]))
            return lines
    pts = _point_lines(lines)
    lines.insert(pts[0], "  units.len.f = 1") if pts else None
    return lines


def m_reverse(lines, rng):
    pts = _point_lines(lines)
    vals = [lines[i] for i in pts][::-1]
    for i, v in zip(pts, vals):
        lines[i] = v
    return lines


def m_repeat(lines, rng):
    pts = _point_lines(lines)
    for i in sorted(rng.choice(pts, size=int(rng.integers(1, 10)), replace=True), reverse=True):
        lines.insert(i, lines[i])
    return lines


def m_zigzag(lines, rng):
    pts = _point_lines(lines)
    for _ in range(int(rng.integers(1, 6))):
        j = int(rng.integers(0, len(pts) - 1))
        a, b = pts[j], pts[j + 1]
        lines[a], lines[b] = lines[b], lines[a]
    return lines


def m_jitter(lines, rng):            # a spike or a step in one point
    pts = _point_lines(lines)
    i = int(rng.choice(pts))
    lead, t = _tokens(lines[i])
    k = int(rng.integers(0, 2))
    t[k] = repr(float(t[k].replace("d", "e").replace("D", "e")) + float(rng.normal(0, 20)))
    lines[i] = _set_tokens(lines[i], lead, t)
    return lines


def m_delete(lines, rng):
    keep = rng.random(len(lines)) > float(rng.uniform(0.05, 0.99))
    return [ln for ln, k in zip(lines, keep) if k]


def m_binary(lines, rng):
    raw = "\n".join(lines).encode()
    mode = int(rng.integers(0, 3))
    if mode == 0:
        return bytes(rng.integers(0, 256, int(rng.integers(1, 4000)), dtype=np.uint8))
    pos = int(rng.integers(0, len(raw)))
    junk = bytes(rng.integers(0, 256, int(rng.integers(1, 200)), dtype=np.uint8))
    return raw[:pos] + junk + (raw[pos:] if mode == 1 else raw[pos + len(junk):])


def m_header(lines, rng):
    heads = [i for i, ln in enumerate(lines) if "=" in ln]
    if not heads:
        lines.insert(0, str(rng.choice(["# comment", "header", "a=b"])))
        return lines
    i = int(rng.choice(heads))
    k = lines[i].split("=")[0]
    lines[i] = k + "= " + str(rng.choice(["", "nan", "'x'", "1e999", "-1", "0", "3.14159", "abc"]))
    return lines


def m_encoding(lines, rng):
    text = "\n".join(lines)
    mode = int(rng.integers(0, 4))
    if mode == 0:
        return b"\xef\xbb\xbf" + text.encode()                   # UTF-8 byte-order mark
    if mode == 1:
        return text.replace("\n", "\r\n").encode()
    if mode == 2:
        return text.encode("utf-16")
    return text.replace("\n", "\r").encode()


def m_extra_columns(lines, rng):
    for i in _point_lines(lines):
        lead, t = _tokens(lines[i])
        lines[i] = _set_tokens(lines[i], lead, t + ["1.0"] * int(rng.integers(1, 3)))
    return lines


def m_few_points(lines, rng):
    pts = _point_lines(lines)
    keep = set(rng.choice(pts, size=min(len(pts), int(rng.integers(0, 14))), replace=False))
    return [ln for i, ln in enumerate(lines) if i not in pts or i in keep]


def m_empty(lines, rng):
    return str(rng.choice(["", "   \n\n", "\n# only a comment\n"]))


MUTATIONS = [m_truncate, m_nan, m_text, m_swap_columns, m_duplicate_column, m_mm_as_m,
             m_m_as_mm, m_header_units, m_reverse, m_repeat, m_zigzag, m_jitter, m_delete,
             m_binary, m_header, m_encoding, m_extra_columns, m_few_points, m_empty]


def plausible(p, kind):
    """What an accepted profile must be: finite, lateral coordinate increasing over the part
    that carries contact, 20-400 mm wide, heights 0.2-200 mm, wheels with a 10-60 mm flange."""
    assert np.all(np.isfinite(p.y)) and np.all(np.isfinite(p.z))
    i0, i1 = int(np.argmax(p.y == p.y_min)), int(np.argmax(p.y == p.y_max))
    assert i1 > i0 and np.all(np.diff(p.y[i0:i1 + 1]) > 0)      # the contact part
    assert p.y_max - p.y_min >= 0.015
    assert 0.02 <= p.y.max() - p.y.min() <= 0.4
    assert 2e-4 <= p.z.max() - p.z.min() <= 0.2
    assert np.all(np.isfinite(p.height(np.linspace(p.y_min, p.y_max, 50))))
    if kind == WHEEL:
        assert 0.010 <= p.flange_height() <= 0.060
        assert p.y_min < 0.0 < p.y_max


def test_fuzz_profile_readers(data_dir, tmp_path):
    bases = _bases(data_dir, tmp_path)
    texts = [b[0].read_text(encoding="utf-8").splitlines() for b in bases]
    base_profiles = [read_profile(src, kind, origin=origin) for src, kind, origin in bases]
    outcome = Counter()
    for i in range(N_PROFILE_FILES):
        rng = np.random.default_rng(i)
        b = i % len(bases)
        src, kind, origin = bases[b]
        mut = MUTATIONS[(i // len(bases)) % len(MUTATIONS)]
        out = mut(list(texts[b]), rng)
        if isinstance(out, list):
            out = "\n".join(out) + "\n"
        if isinstance(out, str):
            out = out.encode("utf-8")
        path = tmp_path / f"f{i:04d}_{mut.__name__[2:]}{src.suffix}"
        path.write_bytes(out)
        try:
            p = read_profile(path, kind, origin=origin)
        except ExurailError as exc:
            assert path.name in str(exc), f"{mut.__name__}: the message does not name the file: {exc}"
            outcome[(mut.__name__, "refused")] += 1
            continue
        except Exception as exc:   # noqa: BLE001 - the point of the test
            pytest.fail(f"{path.name} ({mut.__name__} of {src.name}): {type(exc).__name__}: {exc}")
        try:
            plausible(p, kind)
        except AssertionError:
            pytest.fail(f"{path.name} ({mut.__name__} of {src.name}) was accepted but is not a "
                        f"plausible {kind} profile")
        if mut in (m_binary, m_encoding):
            # accepted despite the damage: only if the damage missed the points
            ref = base_profiles[b]
            assert p.y.size == ref.y.size and np.allclose(p.y, ref.y) and np.allclose(
                p.z, ref.z), f"{path.name} ({mut.__name__}): accepted with other points"
        outcome[(mut.__name__, "accepted")] += 1
    # unit confusion is never read
    for m in ("m_mm_as_m", "m_m_as_mm", "m_swap_columns", "m_duplicate_column"):
        assert outcome[(m, "accepted")] == 0, m
    print({k: v for k, v in sorted(outcome.items())})
    assert sum(outcome.values()) == N_PROFILE_FILES
    assert sum(v for (m, r), v in outcome.items() if r == "accepted") > 50


# -- model files ---------------------------------------------------------------------------
def _model_mutations(base_lines, rng, tmp_path):
    lines = list(base_lines)
    keyed = [i for i, ln in enumerate(lines) if "=" in ln and not ln.lstrip().startswith("#")]
    mode = int(rng.integers(0, 14))
    i = int(rng.choice(keyed))
    key = lines[i].split("=")[0].strip()
    values = ["nan", "inf", "-inf", "true", "[1, 2]", "{a = 1}", "\"\"", "\"abc\"", "1e400",
              "-1.0", "0", "1979-05-27", "\"1813\"", "1_000.0", "0x10", "\"../nowhere.prw\"",
              "\"s1002\"", "\"uic60\"", "1435", "\"1/0\"", "\"auto\"", "2.5", "0.001"]
    if mode == 0:
        lines[i] = f"{key} = {rng.choice(values)}"
    elif mode == 1:
        del lines[i]
    elif mode == 2:
        lines.insert(i, lines[i])                                  # duplicate key
    elif mode == 3:
        lines[i] = f"{key}x = 1.0"                                 # misspelt key
    elif mode == 4:
        lines.insert(i, str(rng.choice(["[nowhere]", "[scenario]", "[[wheelset]]", "[track"])))
    elif mode == 5:
        text = "\n".join(lines)
        return text[: int(rng.integers(0, len(text)))].encode()
    elif mode == 6:
        return bytes(rng.integers(0, 256, int(rng.integers(1, 2000)), dtype=np.uint8))
    elif mode == 7:
        raw = "\n".join(lines).encode()
        pos = int(rng.integers(0, len(raw)))
        return raw[:pos] + bytes(rng.integers(128, 256, 5, dtype=np.uint8)) + raw[pos:]
    elif mode == 8:
        k = str(rng.choice(list(SCHEMA)))
        lines.append(f"{k} = {rng.choice(values)}")                # key in the wrong section
    elif mode == 9:
        lines[i] = lines[i].replace("=", str(rng.choice([":", "==", " "])), 1)
    elif mode == 10:
        for _ in range(3):
            j = int(rng.choice(keyed))
            k = lines[j].split("=")[0].strip()
            lines[j] = f"{k} = {rng.choice(values)}"
    elif mode == 11:
        lines[i] = lines[i] + " " + str(rng.choice(["# ok", "mm", "m/s", "\"x\""]))
    else:                                   # other profiles and placements, named or by file
        data = Path(read_profile.__code__.co_filename).parent / "data" / "profiles"
        choice = {"rail": ["uic60", "60e1", "s1002", str(data / "MBench_UIC60_v3.prr"),
                           str(data / "MBench_UIC60_v3.ban"), str(data / "MBench_S1002_v3.prw")],
                  "new": ["s1002", "s1002-worn", "uic60", str(data / "MBench_S1002_v3.prw"),
                          str(data / "worn_high_mileage.prw"), str(data / "nothing.prw")],
                  "inclination": ["0", "1/20", "0.025", "1/40", "-1/40", "1/0", "abc"],
                  "gauge_m": ["1.432", "1.445", "1.0", "1.6"]}
        for k, opts in choice.items():
            if rng.random() < 0.5:
                j = next(n for n, ln in enumerate(lines) if ln.split("=")[0].strip() == k)
                v = str(rng.choice(opts))
                lines[j] = f"{k} = " + (v if k == "gauge_m" else f'"{v}"')
    return ("\n".join(lines) + "\n").encode()


def test_fuzz_model_files(tmp_path):
    from exurail.modelfile import default_model_path
    from exurail.scenarios.run import build_track
    base = default_model_path().read_text(encoding="utf-8").splitlines()
    outcome = Counter()
    tracks_built = 0
    for i in range(N_MODEL_FILES):
        rng = np.random.default_rng(100000 + i)
        path = tmp_path / f"m{i:03d}.toml"
        path.write_bytes(_model_mutations(base, rng, tmp_path))
        try:
            m = load_model(path)
            for k, (sec, typ, _d, rng_, _m) in SCHEMA.items():
                v = m[k]
                if typ is float:
                    assert isinstance(v, float) and math.isfinite(v) and rng_[0] <= v <= rng_[1]
                else:
                    assert isinstance(v, (str, float, int)) and not isinstance(v, bool), (k, v)
            if any(m[k] != SCHEMA[k][2] for k in ("rail", "new", "worn", "inclination", "gauge_m")):
                build_track(m, "new")                  # profile names and placement are usable
                tracks_built += 1
        except ExurailError as exc:
            # names the model file, or the profile file it points to
            assert path.name in str(exc) or re.search(r"\.(prw|prr|ban|csv)\b", str(exc)), str(exc)
            outcome["refused"] += 1
            continue
        except Exception as exc:   # noqa: BLE001
            pytest.fail(f"{path.name}: {type(exc).__name__}: {exc}\n{path.read_bytes()[:400]!r}")
        outcome["accepted"] += 1
    print(dict(outcome), "tracks built:", tracks_built)
    assert outcome["accepted"] > 20 and outcome["refused"] > 100
