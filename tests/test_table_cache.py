"""The on-disk contact-table cache (exurail.geometry.cache): hits give the built table, any change of
input gives a new entry, a damaged entry is rebuilt, concurrent builders all get a valid table."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from exurail.geometry.cache import ENV_VAR, cache_dir, cached_table, data_digest
from exurail.geometry.placement import WheelsetTrack
from exurail.geometry.tables import ContactTable

GRID = dict(y_range=(-0.004, 0.004), ga_range=(0.0, 0.0), step_y=2e-4, step_ga=1e-3)


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "cache"))
    return tmp_path / "cache"


def entries(folder):
    return sorted((folder / "tables").glob("*.npz"))


def test_location_is_overridable(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "x"))
    assert cache_dir() == tmp_path / "x"
    monkeypatch.setenv(ENV_VAR, "off")
    assert cache_dir() is None
    monkeypatch.delenv(ENV_VAR)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "exurail"


def test_hit_returns_the_built_table(folder, track):
    a = cached_table(track, **GRID)
    assert a.meta["cache"]["hit"] is False and len(entries(folder)) == 1
    b = cached_table(track, **GRID)
    assert b.meta["cache"]["hit"] is True
    fresh = ContactTable.build(track, **GRID)
    for k in fresh.data:
        np.testing.assert_array_equal(b.data[k], fresh.data[k])
    np.testing.assert_array_equal(b.y, fresh.y)


@pytest.mark.parametrize("change", ["r0_right", "gauge", "step_y", "smoothing", "wheel_right"])
def test_any_changed_input_gives_a_new_entry(folder, track, change):
    base = cached_table(track, **GRID)
    grid = dict(GRID)
    if change == "step_y":
        grid["step_y"] = 1e-4
        other = track
    elif change == "r0_right":
        other = WheelsetTrack(r0_right=0.459)
    elif change == "gauge":
        other = WheelsetTrack(gauge=1.436)
    elif change == "smoothing":
        other = WheelsetTrack(wheel_left=track.wheel_left.smoothed(1e-9))
    else:
        from exurail.geometry.profiles import s1002_worn
        other = WheelsetTrack(wheel_right=s1002_worn())
    t = cached_table(other, **grid)
    assert t.meta["cache"]["hit"] is False
    assert t.meta["cache"]["key"] != base.meta["cache"]["key"]
    assert len(entries(folder)) == 2
    assert t.matches(other)


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty", "tampered"])
def test_a_damaged_entry_is_rebuilt_not_trusted(folder, track, damage):
    good = cached_table(track, **GRID)
    (path,) = entries(folder)
    raw = path.read_bytes()
    if damage == "garbage":
        path.write_bytes(os.urandom(len(raw)))
    elif damage == "truncated":
        path.write_bytes(raw[: len(raw) // 2])
    elif damage == "empty":
        path.write_bytes(b"")
    else:   # a readable table with the right metadata but other numbers
        t = ContactTable.load(path)
        t.data["r_left_m"] = t.data["r_left_m"] + 1e-4
        t.save(path)
    again = cached_table(track, **GRID)
    assert again.meta["cache"]["hit"] is False
    assert data_digest(again) == data_digest(good)
    assert cached_table(track, **GRID).meta["cache"]["hit"] is True


def test_an_unwritable_folder_still_gives_the_table(tmp_path, monkeypatch, track):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(ENV_VAR, str(blocker / "cache"))
    msgs = []
    t = cached_table(track, **GRID, log=msgs.append)
    assert t.y.size == 41 and "cannot be written" in msgs[0]


WORKER = """
import json, sys, time
from pathlib import Path
from exurail.geometry.cache import cached_table, data_digest
from exurail.geometry.placement import WheelsetTrack
track = WheelsetTrack()                      # everything imported and set up, then a barrier:
sync, me, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
(sync / me).touch()
while len(list(sync.iterdir())) < n:
    time.sleep(0.005)
tab = cached_table(track, (-0.004, 0.004), (0.0, 0.0), 2e-4, 1e-3)
print(json.dumps({"hit": tab.meta["cache"]["hit"], "digest": data_digest(tab)}))
"""


def test_two_processes_building_at_once_both_get_a_valid_table(folder, track, tmp_path):
    """Three processes ask for the same missing table at the same instant (a barrier): all get
    the same complete table, one builds it and the others wait for it (the lock)."""
    env = dict(os.environ, **{ENV_VAR: str(folder)})
    sync = tmp_path / "sync"
    sync.mkdir()
    n = 3
    procs = [subprocess.Popen([sys.executable, "-c", WORKER, str(sync), str(i), str(n)], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in range(n)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1] for o in outs]
    res = [json.loads(o[0].strip().splitlines()[-1]) for o in outs]
    want = data_digest(ContactTable.build(track, **GRID))
    assert {r["digest"] for r in res} == {want}
    assert sorted(r["hit"] for r in res) == [False] + [True] * (n - 1)
    assert len(entries(folder)) == 1
    assert not [p for p in (folder / "tables").iterdir() if ".tmp" in p.name]


def _digest_of_copy(tmp_path, name, edit=None):
    """The table cache's code digest of a copy of the package, with ``edit`` (a module file
    name) changed by one appended comment line."""
    import shutil
    from pathlib import Path
    import exurail
    root = tmp_path / name
    shutil.copytree(Path(exurail.__file__).parent, root / "exurail",
                    ignore=shutil.ignore_patterns("__pycache__", "data"))
    if edit:
        with open(root / "exurail" / edit, "a") as fh:
            fh.write("\n# changed\n")
    env = dict(os.environ, PYTHONPATH=str(root))
    return subprocess.run([sys.executable, "-c", "from exurail.geometry.cache import _code_digest; "
                           "print(_code_digest())"], env=env, cwd=root, capture_output=True,
                          text=True, check=True).stdout.strip()


@pytest.mark.parametrize("module", ["mechanics/normal_force.py", "mechanics/hertz.py",
                                    "geometry/interpolation.py", "geometry/tables.py",
                                    "geometry/contact_search.py"])
def test_a_change_to_any_module_the_table_build_imports_changes_the_key(tmp_path, module):
    """The table build uses normal_force (share_load, contact_point_terms), hertz (through
    normal_force) and interpolation: a change to any of them must give a new cache entry."""
    from pathlib import Path

    import exurail
    from exurail.geometry.cache import table_modules
    package = Path(exurail.__file__).resolve().parent
    assert module in {f.relative_to(package).as_posix() for f in table_modules()}
    base = _digest_of_copy(tmp_path, "base")
    assert _digest_of_copy(tmp_path, "changed", module) != base
    # a module the table build does not import leaves the key alone
    assert _digest_of_copy(tmp_path, "other", "scenarios/run.py") == base
