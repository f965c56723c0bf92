"""pytest --nbval on these notebooks, several at once (pytest-xdist, ``--dist loadfile``:
all cells of a notebook run in one worker's kernel, in order).

Like ``pyfric reproduce --jobs N``, each worker's notebooks get their share of the
cores for their sweeps (``PYFRIC_SWEEP_WORKERS``), so that the notebooks running at
once do not oversubscribe the machine.  Results do not depend on it.
"""

import os

from pyfric.sweeps import WORKERS_ENV


def pytest_configure(config):
    workers = os.environ.get("PYTEST_XDIST_WORKER_COUNT")
    if workers and WORKERS_ENV not in os.environ:
        os.environ[WORKERS_ENV] = str(max(1, (os.cpu_count() or 1) // int(workers)))
