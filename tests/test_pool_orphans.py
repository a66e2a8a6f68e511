"""A scenario's pool workers end with the process that started them.

``exurail compare``/``sweep``/``critical-speed`` run their cases in a process pool. A parent
killed by ``SIGKILL`` (a CI timeout, the out-of-memory killer, ``kill -9``) used to leave its
workers computing their cases (seen: two workers of a killed ``compare`` ran on for about
34 min of CPU). Both pools (``make_executor("process")`` and ``ensemble.run_cases``' own pool)
are made by ``executors.process_pool``, whose workers watch their parent
(``executors.die_with_parent``). Each test starts a parent process with two busy workers, kills
the parent with ``SIGKILL`` and asserts the workers are gone within 2 s (measured: 11-24 ms;
the watcher waits on the parent's sentinel), under each start method (``forkserver``: the
default from Python 3.14; there the workers' operating-system parent is the fork server).
"""

import os
import selectors
import signal
import subprocess
import sys
import textwrap
import time

import pytest

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc") or sys.platform != "linux",
                                reason="reads process states from /proc (Linux)")

#: the parent: a pool of two workers, each sleeping in a case; prints the workers' pids
PARENT = {
    "make_executor": """
        import time
        from exurail.scenarios.executors import make_executor
        ex = make_executor("process", 2)
        futures = [ex.submit(time.sleep, 120) for _ in range(2)]
        time.sleep(1.0)
        print(" ".join(str(p) for p in ex._processes), flush=True)
        time.sleep(120)
    """,
    "run_cases": """
        import threading, time, multiprocessing
        from exurail.scenarios.ensemble import run_cases
        def report():
            time.sleep(1.5)
            print(" ".join(str(p.pid) for p in multiprocessing.active_children()), flush=True)
        threading.Thread(target=report, daemon=True).start()
        run_cases(time.sleep, [120, 120], processes=2, progress=False)
    """,
}


#: a pool of process_pool under a given start method (the workers start later under spawn)
POOL = """
    import multiprocessing, time
    from exurail.scenarios.executors import process_pool
    ex = process_pool(2, multiprocessing.get_context("{method}"))
    futures = [ex.submit(time.sleep, 120) for _ in range(2)]
    time.sleep({wait})
    print(" ".join(str(p) for p in ex._processes), flush=True)
    time.sleep(120)
"""
PARENT.update({f"process_pool {m}": POOL.format(method=m, wait=w)
               for m, w in (("forkserver", 1.5), ("spawn", 3.0))})


def _alive(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


@pytest.mark.parametrize("pool", sorted(PARENT))
def test_workers_end_when_the_parent_is_killed(pool):
    parent = subprocess.Popen([sys.executable, "-c", textwrap.dedent(PARENT[pool])],
                              stdout=subprocess.PIPE, text=True)
    workers = []
    try:
        sel = selectors.DefaultSelector()
        sel.register(parent.stdout, selectors.EVENT_READ)
        assert sel.select(timeout=60), "the parent did not report its workers within 60 s"
        line = parent.stdout.readline()
        workers = [int(p) for p in line.split()]
        assert len(workers) == 2, f"the parent reported the workers {line!r}"
        assert all(_alive(p) for p in workers), "the workers did not start"
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline and any(_alive(p) for p in workers):
            time.sleep(0.1)
        left = [p for p in workers if _alive(p)]
        assert not left, f"pool workers {left} still run 2 s after their parent was killed"
    finally:
        if parent.poll() is None:
            parent.kill()
        for p in workers:
            if _alive(p):
                os.kill(p, signal.SIGKILL)
