"""Sweeps on Dask (issue 13, deliverable 5): ``exurail sweep --executor dask --workers 2`` (a
``LocalCluster(processes=True, n_workers=2)``) gives the process executor's status, stop
positions, stop messages and errors of every method (only the measured real-time factors
differ); the executor on an existing cluster (``--scheduler``); a clear error naming the extra
when Dask is missing; which option wins.

The cases are chosen so that both kinds of result are compared: at 20 m/s every method
completes (errors against the reference), at 50 m/s x2 the LUT stops (the joint normal/creep
iteration) at its own position. (Until 2026-12-17 the reference stopped there too, on a flight
of more than 30 ms; it now flies and lands, exurail.mbs.wheelset.ReferenceContact._flight.)

Time (measured 2026-12-16 in a fresh clone and venv, 2 cores; with empty caches, that is
``XDG_CACHE_HOME`` on an empty folder): near-idle machine (load ~2), the file alone 48.6 s cold
(37 s of it the process-executor fixture: each of its two workers compiles the four methods'
numba kernels, ~37 s CPU per process, both at once) and 16-18 s warm (before this file shared
one cluster and restarted one worker: 52.5 s and 17.9 s). Inside the whole suite (``.ci/run``'s
command) the kernels and the LUT table are cached by the earlier tests, so the file runs warm:
20.6 + 37.4 + 27.7 s for fixture, Dask sweep and compile test on a machine loaded 7-10 by other
jobs (before: 20.2 + 34.6 + 47.0 s); the cold file alone under that load took 229-399 s. Only
the compile itself is not cut here: a cold file cannot go below it."""

import argparse
import json
import sys

import pytest

from exurail.cli import main
from exurail.errors import InputError
from exurail.scenarios.compare import run_sweep
from exurail.scenarios.executors import INSTALL_HINT, make_executor

#: 20 m/s (was 10 m/s: 1 s of simulated time instead of 2 s per method; review 2026-12-16, the
#: file took ~66 s on the loaded machine) still completes every method, 50 m/s x2 stops three
SPEEDS, SCALES, DISTANCE = [20.0, 50.0], [2.0], 20.0
ARGS = ["--speeds", *map(str, SPEEDS), "--scales", *map(str, SCALES), "--distance", str(DISTANCE)]
NO_DASK = "Dask is not installed (the optional extra: pip install \"exurail[distributed]\")"


def _comparable(results):
    """Every field of every case but the measured real-time factors (wall-clock timings)."""
    return [{k: v for k, v in r.items() if k != "real_time_factor"} for r in results]


def _assert_same(got, expected):
    assert [r["params"] for r in got] == [r["params"] for r in expected]
    for g, e in zip(got, expected):
        where = g["params"]
        assert g["status"] == e["status"], where
        assert g["stopped_at_m"] == e["stopped_at_m"], where
        assert g["messages"] == e["messages"], where
        assert g.get("errors") == e.get("errors"), where
    assert _comparable(got) == _comparable(expected)


@pytest.fixture(scope="module")
def process_sweep(tmp_path_factory):
    """``exurail sweep ... --executor process --workers 2``: its sweep.json."""
    out = tmp_path_factory.mktemp("sweep_process")
    assert main(["sweep", *ARGS, "--executor", "process", "--workers", "2", "--out",
                 str(out)]) == 0
    return json.loads((out / "sweep.json").read_text())


def test_the_compared_sweep_has_completed_and_stopped_runs(process_sweep):
    """The comparison below compares something: errors of completed runs and stop positions
    (at least one stopped run: the LUT; until 2026-12-17 also the reference, on a flight)."""
    slow, fast = process_sweep
    assert set(slow["status"].values()) == {"complete"}
    assert set(slow["errors"]) == {"lut", "expfit", "conicity"}
    assert len(fast["stopped_at_m"]) >= 1 and set(fast["messages"]) == set(fast["stopped_at_m"])
    assert all(0 < x < DISTANCE for x in fast["stopped_at_m"].values())


def test_sweep_command_on_a_local_dask_cluster(process_sweep, tmp_path):
    """The contract's form, ``exurail sweep --executor dask --workers 2 ... --out DIR``: a
    ``LocalCluster(processes=True, n_workers=2)`` (one thread each) runs the cases, and its
    sweep.json holds the process executor's results."""
    pytest.importorskip("distributed", reason=NO_DASK)
    assert main(["sweep", "--executor", "dask", "--workers", "2", *ARGS, "--out",
                 str(tmp_path)]) == 0
    _assert_same(json.loads((tmp_path / "sweep.json").read_text()), process_sweep)
    assert (tmp_path / "sweep.png").is_file()


@pytest.fixture(scope="module")
def cluster_on_an_empty_numba_cache(tmp_path_factory):
    """A ``LocalCluster(processes=True, n_workers=2)`` (one thread each) whose worker processes
    (and any a nanny restarts) run with ``NUMBA_CACHE_DIR`` on an empty folder (the nannies'
    ``env``; this process's environment is left alone); yields the cluster and that folder. One
    cluster for the two tests below: each cluster start spawns two worker processes that import
    Dask (review 2026-12-16)."""
    distributed = pytest.importorskip("distributed", reason=NO_DASK)
    cache = tmp_path_factory.mktemp("numba_cache")
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1,
                                  dashboard_address=":0",
                                  env={"NUMBA_CACHE_DIR": str(cache)}) as cluster:
        yield cluster, cache


def test_the_dask_executor_on_an_existing_cluster(cluster_on_an_empty_numba_cache):
    """``--scheduler ADDRESS``: the cases run on that cluster's worker processes, a case's
    error comes back as itself, and the executor leaves the cluster running when it is done."""
    import distributed
    import os
    cluster, _ = cluster_on_an_empty_numba_cache
    with make_executor("dask", scheduler=cluster.scheduler_address) as ex:
        assert ex.cluster is None and ex.address == cluster.scheduler_address
        pids = {f.result() for f in [ex.submit(os.getpid) for _ in range(4)]}
        with pytest.raises(ValueError, match="invalid literal"):   # a case's own error
            ex.submit(int, "x").result()
    assert os.getpid() not in pids and 1 <= len(pids) <= 2
    with distributed.Client(cluster) as client:        # still up after the executor
        assert len(client.scheduler_info()["workers"]) == 2
        assert client.submit(os.getpid, pure=False).result() in pids


def _compile_at_once(sync_dir, me, n):
    """In a worker: wait until ``n`` workers are here, then call a cached numba kernel of
    exurail's (the LUT interpolation) at the same instant; its result and numba's cache
    statistics."""
    import time
    from pathlib import Path
    import numpy as np
    from exurail.geometry.tables import ContactTable, _lut_vector, packed_layout
    y = np.linspace(-0.002, 0.002, 5)
    data = {c: (np.zeros((1, 5)) if c.startswith(("jump", "has2", "droll_qe", "dz_qe"))
                else np.ones((1, 5)) if c.startswith("g2") else np.outer(np.ones(1), y))
            for c in packed_layout()}
    tab = ContactTable(y=y, ga=np.zeros(1), data=data)
    sync = Path(sync_dir)
    (sync / str(me)).touch()
    t0 = time.monotonic()
    while len(list(sync.iterdir())) < n and time.monotonic() - t0 < 60:
        time.sleep(0.005)
    r = tab.interpolate(np.array([0.0005, -0.0011]))["r_left_m"].tolist()
    st = _lut_vector.stats
    return {"r": r, "hits": sum(st.cache_hits.values()), "misses": sum(st.cache_misses.values()),
            "path": st.cache_path}


def test_two_dask_workers_compiling_into_one_empty_numba_cache(cluster_on_an_empty_numba_cache,
                                                              tmp_path):
    """The workers of a local cluster compile the same kernel into the same empty numba cache
    at the same instant (numba writes each file to a temporary name and renames it): both get
    the right result; a restarted worker (a new process) loads it from that cache. (One worker
    is restarted, not the cluster: ``client.restart()`` took 13 s on the loaded machine, one
    worker 6 s; review 2026-12-16.)"""
    import distributed
    import cloudpickle
    cluster, cache = cluster_on_an_empty_numba_cache
    assert not list(cache.iterdir())                    # nothing compiled into it yet
    cloudpickle.register_pickle_by_value(sys.modules[__name__])   # the task travels by value
    sync = tmp_path / "sync"
    sync.mkdir()
    try:
        with distributed.Client(cluster) as client:
            workers = sorted(client.scheduler_info()["workers"])
            assert len(workers) == 2
            res = client.gather([client.submit(_compile_at_once, str(sync), i, 2, workers=[w],
                                               pure=False) for i, w in enumerate(workers)])
            assert [r["r"] for r in res] == [res[0]["r"]] * 2
            assert res[0]["r"] == pytest.approx([0.0005, -0.0011], abs=1e-15)
            assert all(r["path"].startswith(str(cache)) for r in res)
            # both compiled (neither loaded the other's file): the race really happened
            assert all(r["misses"] >= 1 and r["hits"] == 0 for r in res), res
            client.restart_workers([workers[0]])         # a new worker process
            new = sorted(set(client.scheduler_info()["workers"]) - set(workers))
            assert len(new) == 1
            later = client.submit(_compile_at_once, str(sync), "late", 0, workers=new,
                                  pure=False).result()
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert later["hits"] >= 1 and later["misses"] == 0 and later["r"] == res[0]["r"]
    assert not [p for p in cache.rglob("*") if ".tmp" in p.name]


def test_missing_dask_is_a_clear_error_naming_the_extra(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)      # import distributed fails
    with pytest.raises(InputError, match="exurail\\[distributed\\]"):
        make_executor("dask", 2)
    assert main(["sweep", *ARGS, "--executor", "dask", "--out", str(tmp_path)]) == 1
    assert INSTALL_HINT in capsys.readouterr().err
    assert not (tmp_path / "sweep.json").exists()


def test_option_combinations():
    """``--workers`` wins over ``--processes``; a scheduler only with Dask, and then without
    ``--workers`` (an existing cluster has its own)."""
    from exurail.cli.sweep import workers_of
    assert workers_of(argparse.Namespace(workers=3, processes=1)) == 3
    assert workers_of(argparse.Namespace(workers=None, processes=1)) == 1
    assert workers_of(argparse.Namespace(workers=None, processes=None)) is None
    with pytest.raises(InputError, match="needs --executor dask"):
        make_executor("process", scheduler="tcp://127.0.0.1:8786")
    with pytest.raises(InputError, match="its own workers"):
        make_executor("dask", 2, scheduler="tcp://127.0.0.1:8786")
    with pytest.raises(InputError, match="unknown"):
        make_executor("threads")
    with make_executor("process", 1) as ex:
        assert ex.submit(abs, -2).result() == 2
