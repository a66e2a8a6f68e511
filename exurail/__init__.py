"""exurail: railway wheel-rail contact for the Exudyn multibody engine.

Layered subpackages, each importing only from its own or a lower rank (checked by
``tests/test_architecture.py``): :mod:`exurail.errors` (0); :mod:`exurail.geometry`,
:mod:`exurail.mechanics`, :mod:`exurail.track` (1); :mod:`exurail.methods`,
:mod:`exurail.vehicle` (2); :mod:`exurail.outputs`, :mod:`exurail.modelfile`,
:mod:`exurail.rigs` (3); :mod:`exurail.mbs`, the only one that imports Exudyn (4);
:mod:`exurail.scenarios` (5); :mod:`exurail.cli` (6). Ranks 0-2 import neither Exudyn nor
matplotlib. SI units everywhere inside; millimetres only in profile files.
"""

__version__ = "0.1.0"


def _numba_cache_dir():
    """Where numba caches exurail's compiled kernels: ``$EXURAIL_NUMBA_CACHE`` or the user's
    cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``) ``/exurail/numba/<hash>``, the hash taken
    over every source file of the package. numba itself invalidates a cached function only when
    its own file changes, not when a kernel it calls in another module does (measured: a changed
    ``contact_forces.contact_kernel`` kept running in the cached ``wheelset._generalized``), so
    a cache per source state is the safe one. The walk covers every subpackage; each file
    enters with its path relative to the package. Where that folder cannot be written, a per-user
    folder in the temporary directory. A ``NUMBA_CACHE_DIR`` set by the user is kept."""
    import hashlib
    import os
    import sys
    import tempfile

    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = os.path.dirname(os.path.abspath(__file__))
    h = hashlib.sha256(__version__.encode())
    for root, _dirs, files in sorted(os.walk(here)):
        for f in sorted(files):
            if f.endswith(".py"):
                path = os.path.join(root, f)
                with open(path, "rb") as fh:
                    h.update(os.path.relpath(path, here).replace(os.sep, "/").encode() + fh.read())
    tag = h.hexdigest()[:16]

    def writable(folder):
        try:
            os.makedirs(folder, exist_ok=True)
            tempfile.TemporaryFile(dir=folder).close()
            return True
        except OSError:
            return False

    user = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(os.environ.get("EXURAIL_NUMBA_CACHE") or
                          os.path.join(user, "exurail", "numba"), tag)
    if not writable(folder):
        uid = os.getuid() if hasattr(os, "getuid") else os.getpid()
        folder = os.path.join(tempfile.gettempdir(), f"exurail-numba-{uid}", tag)
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:               # numba read its configuration already
        sys.modules["numba"].config.CACHE_DIR = folder


_numba_cache_dir()
