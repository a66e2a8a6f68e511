"""The package installs like a real one: run-time data is package data (no symlinks), the
packaged model is the provenance folder's file, kernels are compiled before the solve is timed,
and two identical runs write identical files."""

import subprocess
import sys
import textwrap
from pathlib import Path

import exurail

ROOT = Path(__file__).resolve().parents[1]
PKG = Path(exurail.__file__).resolve().parent


def test_package_data_has_no_symlinks():
    links = [p for p in (PKG / "data").rglob("*") if p.is_symlink()]
    assert not links, f"symlinks are not package data: {links}"


def test_packaged_model_is_the_provenance_folders_file():
    """models/<name>/model.toml (beside its README) is the source of truth; the packaged copy
    under exurail/data/models must be byte-identical (copy it after editing)."""
    src = sorted((ROOT / "models").glob("*/model.toml"))
    assert src
    for f in src:
        packaged = PKG / "data" / "models" / f.parent.name / "model.toml"
        assert packaged.is_file(), f"{f} is not packaged: copy it to {packaged}"
        assert packaged.read_bytes() == f.read_bytes(), (
            f"{packaged} differs from {f}: copy the provenance folder's file into the package")
    packaged = sorted((PKG / "data" / "models").glob("*/model.toml"))
    assert [p.parent.name for p in packaged] == [f.parent.name for f in src]


def test_kernels_are_compiled_before_the_timed_solve():
    """In a fresh process, every kernel the solve calls has a compiled signature when the timer
    starts (so ``real_time_factor`` excludes compilation)."""
    code = textwrap.dedent("""
        import exurail.mbs.simulate as S, exurail.scenarios.run as R, exurail.mbs.wheelset as W
        import exurail.mbs.contact as C
        seen = {}
        orig = S._warm_up
        def spy(mbs, c, constrained):
            orig(mbs, c, constrained)
            if constrained:          # the contact element's kernels (exurail.mbs.contact)
                # (the user functions' and the pre-step's; _jacobian_all is called inside
                # _jacobian_step only)
                mod, names = C, ("_forces_all", "_forces_step", "_jacobian_step",
                                 "_constraints_all", "_converged_forces", "_carry_friction",
                                 "_carry_sharing")
            else:
                mod, names = W, ("_ref_generalized", "_ref_jacobian")
            seen.update({n: len(getattr(mod, n).signatures) for n in names})
        S._warm_up = spy
        from exurail.modelfile import load_model
        m = load_model().set(["distance_m=0.3"])
        tr = R.build_track(m, "new")
        irr = R.irregularities_for(m)
        r = S.simulate(m, tr, R.build_method("conicity", tr, m), irr, "new", progress=False)
        assert r.status == "complete", r.message
        print(seen)
        assert seen and all(v > 0 for v in seen.values()), seen
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr


def test_two_runs_write_byte_identical_csv_files(tmp_path):
    """Repeatable results: the same inputs give the same CSV files, byte for byte (all three
    methods; the second run loads the contact table from the cache the first one wrote)."""
    from exurail.cli import main
    for d in ("a", "b"):
        assert main(["run", "--method", "all", "--profile", "new", "--set", "distance_m=2",
                     "--out", str(tmp_path / d), "--quiet"]) == 0
    names = sorted(p.name for p in (tmp_path / "a").glob("*.csv"))
    assert names == ["new_conicity.csv", "new_expfit.csv", "new_lut.csv"]
    for n in names:
        assert (tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes(), n


KERNEL_WORKER = """
import json, sys, time
from pathlib import Path
import numpy as np
from exurail.geometry.tables import ContactTable, _lut_vector, packed_layout
sync, me, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
y = np.linspace(-0.002, 0.002, 5); ga = np.zeros(1)
data = {c: (np.zeros((1, 5)) if c.startswith(("jump", "has2", "droll_qe", "dz_qe"))
            else np.ones((1, 5)) if c.startswith("g2") else np.outer(np.ones(1), y))
        for c in packed_layout()}
tab = ContactTable(y=y, ga=ga, data=data)
(sync / me).touch()
while len(list(sync.iterdir())) < n:
    time.sleep(0.005)
r = tab.interpolate(np.array([0.0005, -0.0011]))
st = _lut_vector.stats
print(json.dumps({"r": r["r_left_m"].tolist(), "hits": sum(st.cache_hits.values()),
                  "misses": sum(st.cache_misses.values()), "path": st.cache_path}))
"""


def test_compiled_kernels_cached_safely_by_concurrent_processes(tmp_path):
    """Three processes compile the same kernel into an empty numba cache at the same instant
    (numba writes each cache file to a temporary name and renames it): all get the right
    result, and a later process loads the kernel from that cache instead of compiling it."""
    import json
    import os
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    sync = tmp_path / "sync"
    sync.mkdir()
    n = 3
    procs = [subprocess.Popen([sys.executable, "-c", KERNEL_WORKER, str(sync), str(i), str(n)],
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in range(n)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1][-2000:] for o in outs]
    res = [json.loads(o[0].strip().splitlines()[-1]) for o in outs]
    assert all(r["r"] == res[0]["r"] for r in res)
    np_r = res[0]["r"]
    assert abs(np_r[0] - 0.0005) < 1e-15 and abs(np_r[1] + 0.0011) < 1e-15
    assert all(r["path"].startswith(str(tmp_path / "numba")) for r in res)
    (sync / "late").mkdir()          # the barrier is open for the later process
    later = subprocess.run([sys.executable, "-c", KERNEL_WORKER, str(sync), "x", "0"], env=env,
                           capture_output=True, text=True, timeout=300)
    assert later.returncode == 0, later.stderr[-2000:]
    late = json.loads(later.stdout.strip().splitlines()[-1])
    assert late["hits"] >= 1 and late["misses"] == 0 and late["r"] == np_r
    assert not [p for p in (tmp_path / "numba").rglob("*") if ".tmp" in p.name]
