"""Where the chunks of a sweep run: in-process, a local process pool, any
:class:`concurrent.futures.Executor`, or a Dask ``distributed`` cluster.

The result never depends on the executor (the reduction runs once, in the
calling process); the executor only decides how fast it arrives.
"""

from __future__ import annotations

import concurrent.futures as cf
import os

from .. import _validate as _v

__all__ = ["SerialExecutor", "WORKERS_ENV", "default_workers", "parallelism",
           "resolve_executor", "in_flight", "connect_scheduler"]

#: Environment variable that sets the default number of sweep workers.
#: ``pyfric reproduce --jobs N`` sets it in every notebook kernel it starts
#: (cores // N), so that N notebooks sweeping at once do not oversubscribe
#: the machine.
WORKERS_ENV = "PYFRIC_SWEEP_WORKERS"


class SerialExecutor(cf.Executor):
    """A :class:`concurrent.futures.Executor` that runs each task at submit.

    For debugging and for ``workers=1``: no process start-up, no pickling.
    """

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            future.set_exception(exc)
        return future


def default_workers() -> int:
    """Workers of the default pool: ``$PYFRIC_SWEEP_WORKERS`` if set, else all cores."""
    text = os.environ.get(WORKERS_ENV, "").strip()
    if not text:
        return os.cpu_count() or 1
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"environment variable {WORKERS_ENV} must be an integer >= 1, "
                         f"got {text!r}")
    return value


def _process_pool(workers):
    import multiprocessing as mp

    # forkserver with pyfric preloaded: workers start by forking a process
    # that has already imported numpy and the kernels (fast), without
    # forking the caller's threads (tqdm's monitor, Dask, ...).
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["pyfric.sweeps"])
    else:  # pragma: no cover - Windows, macOS without forkserver
        ctx = mp.get_context("spawn")
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx)


def _is_dask_client(obj) -> bool:
    return hasattr(obj, "get_executor") and not isinstance(obj, cf.Executor)


def parallelism(executor, workers) -> int:
    """How many chunks can run at once: the hint for the default chunk size."""
    if executor is None:
        workers = default_workers() if workers is None else workers
        return _v.integer("workers", workers, minimum=1)
    if _is_dask_client(executor):
        return sum(executor.nthreads().values()) or 1
    size = getattr(executor, "_max_workers", None)  # Process/ThreadPoolExecutor
    if isinstance(size, int) and size > 0:
        return size
    return 2 * (workers if workers is not None else default_workers())


def resolve_executor(executor, workers):
    """(executor, owned) for :func:`pyfric.sweep`; owned ones are shut down by it."""
    if executor is not None:
        if _is_dask_client(executor):  # a dask.distributed Client
            return executor.get_executor(), False
        if not isinstance(executor, cf.Executor):
            raise ValueError(
                "executor must be a concurrent.futures.Executor or a "
                f"dask.distributed Client, got {type(executor).__name__}"
            )
        return executor, False
    workers = default_workers() if workers is None else workers
    workers = _v.integer("workers", workers, minimum=1)
    if workers == 1:
        return SerialExecutor(), True
    return _process_pool(workers), True


def in_flight(pool, todo: int) -> int:
    """How many chunks to keep submitted at once."""
    if isinstance(pool, SerialExecutor):
        return 1
    workers = getattr(pool, "_max_workers", None)  # Process/ThreadPoolExecutor
    if isinstance(workers, int) and workers > 0:
        return 2 * workers
    return todo  # e.g. Dask: its scheduler queues and balances


def connect_scheduler(address: str, timeout: float = 30.0):
    """A ``distributed.Client`` connected to the scheduler at ``address``.

    Raises ValueError (naming the address) when Dask is missing or the
    scheduler does not answer.
    """
    try:
        import distributed
    except ImportError:
        raise ValueError("--scheduler needs Dask distributed: "
                         "pip install 'pyfric[dask]'") from None
    try:
        return distributed.Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ValueError(f"--scheduler {address}: cannot connect to a Dask scheduler "
                         f"there ({exc})") from None
